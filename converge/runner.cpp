#include "converge/runner.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <time.h>

#include "common/errors.hpp"
#include "common/format.hpp"

namespace dem::converge {

namespace {

std::string num(double v) { return format_number(v); }

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::size_t files_in(const std::string& dir) {
  std::error_code ec;
  if (dir.empty() || !std::filesystem::is_directory(dir, ec)) return 0;
  std::size_t n = 0;
  for (auto it = std::filesystem::directory_iterator(dir, ec); it != std::filesystem::directory_iterator(); ++it) ++n;
  return n;
}

}  // namespace

lab::SpecimenScale BaseSpec::scale() const { return lab::lab_test(test, "converge").scale(spec); }

double BaseSpec::d_mean() const { return spec.at("d_mean").get<double>(); }

nlohmann::json BaseSpec::to_json() const {
  return {{"test", test},
          {"params", lab::to_json(params)},
          {"settings", schema::to_json(lab::lab_settings_schema(), settings)},
          {"spec", spec}};
}

BaseSpec default_base(const std::string& test) {
  BaseSpec b;
  const lab::LabTestType& t = lab::lab_test(test, "dem converge");
  b.test = t.name;
  b.spec = t.complete_spec(t.small_spec, "converge " + b.test);
  return b;
}

nlohmann::json RunConfig::to_json() const {
  return {{"knob", converge::to_string(knob)}, {"value", value}, {"seed", seed}, {"spec", spec.to_json()}};
}

RunConfig apply_knob(const BaseSpec& base, Knob knob, double value, std::uint64_t seed, const std::string& loading) {
  RunConfig c;
  c.spec = base;
  c.knob = knob;
  c.value = value;
  c.seed = seed;
  const std::string where = "--values: " + converge::to_string(knob);
  if (!std::isfinite(value) || (!(value > 0) && knob != Knob::local_damping))
    throw_out_of_range("--values", converge::to_string(knob), value, "> 0");
  switch (knob) {
    case Knob::resolution: {
      const double side = base.scale().smaller_side;
      const double d = value >= 1 ? side / value : value;
      if (!(d > 0 && d <= 0.25 * side))
        throw InputError("--values: resolution = " + num(value) + " gives d_mean " + num(d) +
                         " m: allowed at least 4 particles across the smaller side " + num(side) + " m");
      c.spec.spec["d_mean"] = d;
      c.spec.spec = lab::lab_test(base.test, where).complete_spec(c.spec.spec, where);
      break;
    }
    case Knob::dt_factor:
      // Above 0.7 the lab refuses (damped packings fail from 0.82); the stability map probes
      // beyond it separately (dem converge stability).
      lab::lab_settings_schema().set_number(c.spec.settings, "dt_factor", value, "--values");
      break;
    case Knob::loading_speed: lab::lab_settings_schema().set_number(c.spec.settings, "loading_speed", value, "--values"); break;
    case Knob::local_damping: lab::lab_settings_schema().set_number(c.spec.settings, "local_damping", value, "--values"); break;
  }
  if (!loading.empty()) c.spec.settings.loading = lab::parse_loading(loading, "--loading");
  return c;
}

lab::LabResult run_lab_test(const RunConfig& c) {
  const BaseSpec& b = c.spec;
  const lab::LabTestType& test = lab::lab_test(b.test, "converge");
  lab::RunContext context;
  context.threads = 1;
  context.cache_dir = b.cache_dir;
  const std::size_t cached_before = files_in(b.cache_dir);
  const double cpu0 = process_cpu_s();
  lab::LabResult out = test.run(b.params, b.spec, b.settings, c.seed, context);
  out.outcomes["cpu_s"] = process_cpu_s() - cpu0;
  if (!b.cache_dir.empty() && files_in(b.cache_dir) > cached_before) out.outcomes["sample_generated_in_run"] = 1.0;
  return out;
}

}  // namespace dem::converge
