#pragma once
// The optimiser stability map: each algorithm from several starting points (the spec's start
// and a deterministic Latin hypercube of further ones), with the evaluations it needed to meet
// every target, its wall time, and how it failed otherwise (roundoff-limited, budget exhausted,
// tolerance reached, bound hugging = the best point on a bound of some parameter).
// Each run is a calibration campaign of its own in the database, so a repeated point is replayed
// and a repeated test run read back, never run twice.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibrate/calibration.hpp"
#include "calibrate/spec.hpp"

namespace dem::calibrate {

struct CompareOptions {
  std::vector<Algorithm> algorithms = {Algorithm::bobyqa, Algorithm::sbplx};
  int starts = 3;
  CalibrationOptions calibration;  // database, threads, progress
};

struct CompareRow {
  Algorithm algorithm = Algorithm::bobyqa;
  int start = 0;                  // 0: the spec's start
  std::vector<double> start_x;    // normalised
  int evaluations = 0;
  int to_target = -1;             // evaluations until every target was met (-1: never)
  double wall_s = 0;
  std::string result;             // plain words
  std::string failure_mode;       // "none", "bound hugging (kn at max)", "roundoff-limited", ...
  double best_objective = 0;
  std::int64_t model_calls = 0;
};

// The start points: the spec's start, then starts - 1 Latin hypercube points (seed screen_seed + 1).
std::vector<std::vector<double>> compare_starts(const CalibrationSpec& spec, int starts);

// "none" when the targets are met (with " (... on a bound)" if so), else "bound hugging (...)"
// when the best point lies within 1e-3 of a bound in normalised coordinates, else the result words.
std::string failure_mode(const CalibrationSpec& spec, const CalibrationResult& result);

std::vector<CompareRow> compare_algorithms(const CalibrationSpec& spec, const MacroModel& model,
                                           const CompareOptions& options);

std::string compare_table(const std::vector<CompareRow>& rows);
nlohmann::json compare_json(const std::vector<CompareRow>& rows);

}  // namespace dem::calibrate
