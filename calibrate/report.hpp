#pragma once
// What a calibration hands over: the calibrated parameter set (results/calibrated.json: the
// MicroParams fields plus a "calibration" metadata object), a Table 2-like table, the one-object
// --json summary, a chart of the history, and the progress lines.
#include <string>

#include <nlohmann/json.hpp>

#include "calibrate/calibration.hpp"
#include "calibrate/spec.hpp"
#include "engine/lab/micro_params.hpp"

namespace dem::calibrate {

// {"properties": {"E": {"target", "dem", "scatter", "se", "ci95", "rel_error", "tolerance",
//  "within_tolerance"}, "nu": ..., "ucs": ..., "tensile": ...}, "evaluations": n, "wall_s": t,
//  "result": "...", "targets_met" (on the holdout seeds too, and resolved), "training_met",
//  "resolved" (every standard error at most half its tolerance on both seed sets), "holdout": {"seeds",
//  "E": {"dem", "scatter", "se", "ci95", "rel_error", "within_tolerance"}, ...} or null,
//  "best_evaluation" (1-based), "model_calls", "replayed", "parameters" (free values)}.
// SI units. Without a successful evaluation dem, scatter and rel_error are null.
nlohmann::json summary_json(const CalibrationSpec& spec, const CalibrationResult& result);

// {"parameters": to_json(best parameters), "calibration": {"name", "spec_hash", "code_version",
// "targets", "achieved", "holdout", "free", "seeds", "holdout_seeds", "algorithm", "evaluations",
// "best_evaluation", "result", "targets_met", "training_met", "resolved", "detail"}}: the form `study` reads (study/campaign.hpp resolve_parameters takes a
// "parameters" member). Throws std::runtime_error when no evaluation succeeded.
nlohmann::json calibrated_json(const CalibrationSpec& spec, const CalibrationResult& result);

// Reads a calibrated.json ({"parameters", "calibration"}), or a plain micro-parameter object
// (with or without "calibration" beside the fields), through micro_params_from_json.
lab::MicroParams load_calibrated(const std::string& path);

// Writes text to path through a temporary file in the same directory and a rename, creating
// the parent directories: a reader sees the old file or the whole new one.
void write_file_atomic(const std::string& path, const std::string& text);

// "results/calibrated.json" -> "results/calibrated.png".
std::string chart_path_for(const std::string& output_path);
// Objective (with the best so far) and each property's |relative error| vs evaluation number,
// tolerances dashed; written atomically.
void write_history_chart(const CalibrationSpec& spec, const CalibrationResult& result, const std::string& path);

// The text report: a table of the properties that fits 100 columns (wide: seed scatter and the
// long property names too), the calibrated parameters, the counts and the result word.
std::string summary_table(const CalibrationSpec& spec, const CalibrationResult& result, bool wide = false);

// "eval 7/60 local: E -3.1% nu +1.2% ucs +0.4% tensile -0.8% | obj 1.2e-03 | best #5 4.5e-04 | 12 s, ETA 40 s"
std::string progress_line(const Progress& p);

}  // namespace dem::calibrate
