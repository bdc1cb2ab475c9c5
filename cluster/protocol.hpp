#pragma once
// The messages between the coordinator (rank 0, the only process that touches the database)
// and the ranks that compute. One exchange per run:
//   0 -> r  work      the run's description (CBOR of a JSON object the handler understands)
//   r -> 0  progress  now and then: x, stress, failures (3 x 8 bytes)
//   r -> 0  file      zero or more (artifacts sent to rank 0): path relative to its root, bytes
//   r -> 0  result | failed | interrupted   the encoded RunResult, or the reason
//   0 -> r  cancel    rank 0 was stopped: the run stops at its next progress point
//   0 -> r  stop      no more work: the rank returns
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

namespace dem::cluster {

enum Tag : int {
  kWork = 1,
  kCancel = 2,
  kStop = 3,
  kProgress = 10,
  kFile = 11,
  kResult = 12,
  kFailed = 13,
  kInterrupted = 14,
};

struct Progress {
  double x = 0, stress = 0;
  std::int64_t failures = 0;
};

std::string encode_progress(const Progress& p);
Progress decode_progress(std::string_view bytes);

// A file sent to rank 0: its path relative to rank 0's artifact root, and its bytes.
std::string encode_file(std::string_view relative_path, std::string_view content);
std::pair<std::string, std::string> decode_file(std::string_view bytes);

}  // namespace dem::cluster
