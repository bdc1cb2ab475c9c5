#pragma once
// A RunResult as bytes, for sending a finished run from the process that computed it to the
// one that records it (cluster/): exact (every double keeps its bits, NaN and infinities
// included), compact (series and events as packed columns) and checked on decoding (a truncated
// or foreign buffer throws, it never yields a partial result).
#include <string>
#include <string_view>

#include "store/results_db.hpp"

namespace dem::store {

std::string encode_run_result(const RunResult& r);
// Throws std::runtime_error naming what was cut off or wrong.
RunResult decode_run_result(std::string_view bytes);

}  // namespace dem::store
