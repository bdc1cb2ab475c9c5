#pragma once
// One test run of a calibration: the model called for a test, a parameter set and a seed, its
// outcome checked and turned into the row the results database records; and the same as a
// work item that another rank of a cluster job runs (cluster/), bit for bit the same.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "calibrate/macro_model.hpp"
#include "calibrate/spec.hpp"
#include "cluster/server.hpp"
#include "store/results_db.hpp"

namespace dem::calibrate {

// Why the outcome cannot be used (a required property missing or not a positive finite
// number), or nothing.
std::optional<std::string> check_outcome(const std::string& test, const TestOutcome& out);

// Runs the test; throws when the model fails or its outcome does not pass check_outcome.
store::RunResult run_test(const MacroModel& model, const std::string& test, const lab::MicroParams& p,
                          std::uint64_t seed);

// The work item of one test run, and the handler that runs such items on a serving rank.
nlohmann::json test_work(const std::string& test, const lab::MicroParams& p, std::uint64_t seed);
cluster::Handler test_handler(const MacroModel& model);

}  // namespace dem::calibrate
