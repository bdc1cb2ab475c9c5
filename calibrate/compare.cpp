#include "calibrate/compare.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

#include "calibrate/evaluator.hpp"
#include "calibrate/parameter_space.hpp"

#include "common/format.hpp"

namespace dem::calibrate {

namespace {



std::string on_bounds(const CalibrationSpec& spec, const EvaluationRecord& best) {
  constexpr double kEdge = 1e-3;
  std::string out;
  for (std::size_t i = 0; i < spec.free.size(); ++i) {
    const double u = best.x[i];
    if (u > kEdge && u < 1 - kEdge) continue;
    out += (out.empty() ? "" : ", ") + spec.free[i].name + (u <= kEdge ? " at min" : " at max");
  }
  return out;
}

}  // namespace

std::vector<std::vector<double>> compare_starts(const CalibrationSpec& spec, int starts) {
  const ParameterSpace space(spec);
  std::vector<std::vector<double>> out = {space.start()};
  if (starts > 1) {
    for (auto& x : latin_hypercube(starts - 1, space.dimension(), spec.algorithm.screen_seed + 1)) out.push_back(x);
  }
  return out;
}

std::string failure_mode(const CalibrationSpec& spec, const CalibrationResult& result) {
  if (!result.best) return "failure (no evaluation succeeded)";
  const std::string bounds = on_bounds(spec, result.history[static_cast<std::size_t>(*result.best)]);
  if (result.targets_met) return bounds.empty() ? "none" : "none (" + bounds + ")";
  if (!bounds.empty()) return "bound hugging (" + bounds + ")";
  return result.result;
}

std::vector<CompareRow> compare_algorithms(const CalibrationSpec& spec, const MacroModel& model,
                                           const CompareOptions& options) {
  const ParameterSpace space(spec);
  const auto starts = compare_starts(spec, std::max(1, options.starts));
  std::vector<CompareRow> rows;
  for (Algorithm a : options.algorithms) {
    for (std::size_t s = 0; s < starts.size(); ++s) {
      CalibrationSpec run = spec;
      run.algorithm.name = a;
      for (int i = 0; i < space.dimension(); ++i) run.free[static_cast<std::size_t>(i)].start = space.to_value(i, starts[s][static_cast<std::size_t>(i)]);
      for (const auto& f : run.free) lab::set_param(run.base, f.name, f.start);
      CalibrationOptions o = options.calibration;
      o.campaign_name = spec.name + "/compare";
      const CalibrationResult r = run_calibration(run, model, o);
      CompareRow row;
      row.algorithm = a;
      row.start = static_cast<int>(s);
      row.start_x = starts[s];
      row.evaluations = static_cast<int>(r.history.size());
      row.to_target = r.first_within ? *r.first_within + 1 : -1;
      row.wall_s = r.wall_s;
      row.result = r.result;
      row.failure_mode = failure_mode(run, r);
      row.best_objective = r.best ? r.history[static_cast<std::size_t>(*r.best)].objective : 0.0;
      row.model_calls = r.model_calls;
      rows.push_back(row);
    }
  }
  return rows;
}

std::string compare_table(const std::vector<CompareRow>& rows) {
  std::ostringstream out;
  out << pad_cell("Algorithm", 15) << pad_cell("Start", 7) << pad_cell("Evaluations", 13) << pad_cell("To target", 11)
      << pad_cell("Wall s", 9) << pad_cell("Best obj", 11) << pad_cell("Result", 19) << "Failure mode\n";
  for (const auto& r : rows) {
    out << pad_cell(name(r.algorithm), 15) << pad_cell(std::to_string(r.start), 7) << pad_cell(std::to_string(r.evaluations), 13)
        << pad_cell(r.to_target > 0 ? std::to_string(r.to_target) : "-", 11) << pad_cell(format_printf("%.1f", r.wall_s), 9)
        << pad_cell(format_printf("%.3g", r.best_objective), 11) << pad_cell(r.result, 19) << r.failure_mode << "\n";
  }
  // Per algorithm: success rate and the median evaluations to target.
  std::map<std::string, std::vector<int>> successes;
  std::map<std::string, int> totals;
  std::vector<std::string> order;
  for (const auto& r : rows) {
    const std::string n = name(r.algorithm);
    if (!totals.count(n)) order.push_back(n);
    ++totals[n];
    if (r.to_target > 0) successes[n].push_back(r.to_target);
  }
  out << "\n";
  for (const auto& n : order) {
    auto v = successes[n];
    std::sort(v.begin(), v.end());
    out << pad_cell(n, 15) << v.size() << "/" << totals[n] << " starts met the targets";
    if (!v.empty()) {
      const double median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
      out << ", median " << format_printf("%g", median) << " evaluations (min " << v.front() << ", max " << v.back() << ")";
    }
    out << "\n";
  }
  return out.str();
}

nlohmann::json compare_json(const std::vector<CompareRow>& rows) {
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& r : rows)
    runs.push_back({{"algorithm", name(r.algorithm)},
                    {"start", r.start},
                    {"start_x", r.start_x},
                    {"evaluations", r.evaluations},
                    {"to_target", r.to_target > 0 ? nlohmann::json(r.to_target) : nlohmann::json(nullptr)},
                    {"wall_s", r.wall_s},
                    {"result", r.result},
                    {"failure_mode", r.failure_mode},
                    {"best_objective", r.best_objective},
                    {"model_calls", r.model_calls}});
  return {{"runs", runs}};
}

}  // namespace dem::calibrate
