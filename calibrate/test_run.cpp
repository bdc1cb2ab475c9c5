#include "calibrate/test_run.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/format.hpp"

namespace dem::calibrate {

namespace {

std::optional<std::string> check_value(const TestOutcome& out, const char* name) {
  const auto it = out.values.find(name);
  if (it == out.values.end()) return std::string("the model returned no '") + name + "'";
  if (!(std::isfinite(it->second) && it->second > 0))
    return std::string(name) + " = " + format_number(it->second) + " is not a positive finite number";
  return std::nullopt;
}

}  // namespace

std::optional<std::string> check_outcome(const std::string& test, const TestOutcome& out) {
  for (Property p : kProperties)
    if (property_source(p).test == test)
      if (auto e = check_value(out, property_source(p).outcome)) return e;
  return std::nullopt;
}

store::RunResult run_test(const MacroModel& model, const std::string& test, const lab::MicroParams& p,
                          std::uint64_t seed) {
  const TestOutcome out = model.run(test, p, seed);
  if (auto err = check_outcome(test, out)) throw std::runtime_error(*err);
  store::RunResult result;
  result.outcomes = out.values;
  for (const auto& c : out.curves) result.series.push_back({c.name, c.x, c.y});
  result.wall_s = out.wall_s;
  result.particles = out.particles;
  result.steps = out.steps;
  result.threads = out.threads;
  return result;
}

nlohmann::json test_work(const std::string& test, const lab::MicroParams& p, std::uint64_t seed) {
  return {{"test", test}, {"params", lab::to_json(p)}, {"seed", seed}};
}

cluster::Handler test_handler(const MacroModel& model) {
  return [model](const nlohmann::json& work, const std::function<void(const cluster::Progress&)>&) {
    const std::string test = work.at("test").get<std::string>();
    const auto& tests = calibration_tests();
    if (std::find(tests.begin(), tests.end(), test) == tests.end())
      throw std::runtime_error("calibration work names an unknown test '" + test + "'");
    cluster::ServedRun run;
    run.result = run_test(model, test, lab::micro_params_from_json(work.at("params"), "calibration work"),
                          work.at("seed").get<std::uint64_t>());
    return run;
  };
}

}  // namespace dem::calibrate
