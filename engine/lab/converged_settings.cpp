#include "engine/lab/converged_settings.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "common/errors.hpp"
#include "common/format.hpp"
#include "common/json_file.hpp"
#include "engine/lab/convergence_knob.hpp"
#include "engine/lab/lab_registry.hpp"

namespace dem::lab {

namespace {

double number_at(const nlohmann::json& j, const std::string& key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number())
    throw InputError(where + ": '" + key + "' is missing or not a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw InputError(where + ": '" + key + "' is not finite");
  return v;
}

std::string pct(double x) { return format_number(100 * x, 2) + "%"; }

}  // namespace

ConvergedSettings converged_settings_from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw InputError(source + ": expected a JSON object (chosen settings of `dem converge choose`)");
  ConvergedSettings c;
  c.source = source;
  if (!j.contains("test") || !j["test"].is_string()) throw InputError(source + ": 'test' is missing");
  c.test = j["test"].get<std::string>();
  c.tolerance = number_at(j, "tolerance", source);
  const nlohmann::json knobs = j.value("knobs", nlohmann::json::object());
  if (!knobs.is_object()) throw InputError(source + ": 'knobs' must be an object");
  for (const auto& [name, k] : knobs.items()) {
    if (const auto now = renamed_knob(name))
      throw InputError(source + ": knobs." + name + ": is now '" + *now + "', the name of the lab setting it varies "
                       "(rename the key, or choose again with dem converge choose)");
    const std::vector<std::string> known = knob_names();
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw InputError(source + ": knobs." + name + ": unknown knob (known: " + join_names(known) + ")");
    const std::string where = source + ": knobs." + name;
    ConvergedKnob knob;
    knob.value = number_at(k, "value", where);
    knob.reference = number_at(k, "reference", where);
    knob.error = number_at(k, "error", where);
    knob.cost_ratio = number_at(k, "cost_ratio", where);
    if (k.contains("resolved")) {
      if (!k.at("resolved").is_boolean()) throw InputError(where + ".resolved: must be true or false");
      knob.resolved = k.at("resolved").get<bool>();
      knob.error_se = k.contains("error_se") ? number_at(k, "error_se", where) : 0.0;
      knob.allowance = k.contains("allowance") ? number_at(k, "allowance", where) : 0.0;
    }
    c.knobs.emplace_back(name, knob);
  }
  const auto require_range = [&](const std::string& key, double v, bool ok, const std::string& allowed) {
    require_field(ok, source, key, v, allowed);
    return v;
  };
  for (const auto& [name, k] : c.knobs) {
    (void)k;
    if (name == to_string(Knob::loading_speed)) {
      const double r = number_at(j, "strain_rate", source);
      c.strain_rate = require_range("strain_rate", r, r > 0 && r <= 1e3, "a strain rate in (0, 1000] 1/s");
      if (j.contains("loading")) {
        if (!j.at("loading").is_string()) throw InputError(source + ": 'loading' must be a lab.loading name");
        c.loading = parse_loading(j.at("loading").get<std::string>(), source);
      }
    } else if (name == to_string(Knob::dt_factor)) {
      const double f = number_at(j, "dt_factor", source);
      c.dt_factor = require_range("dt_factor", f, f > 0 && f <= 0.7, "a share of the critical step in (0, 0.7]");
    } else if (name == to_string(Knob::local_damping)) {
      const double a = number_at(j, "local_damping", source);
      c.local_damping = require_range("local_damping", a, a >= 0 && a < 1, "a local damping in [0, 1)");
    } else {
      const double n = number_at(j, "particles_across", source);
      c.particles_across = require_range("particles_across", n, n >= 5 && n <= 1e4, "a particle count in [5, 1e4]");
    }
  }
  return c;
}

std::string converged_file_name(const std::string& test) { return "chosen-" + test + ".json"; }

std::optional<ConvergedSettings> read_converged_settings(const std::filesystem::path& dir, const std::string& test) {
  const std::filesystem::path path = dir / converged_file_name(test);
  if (!std::filesystem::exists(path)) return std::nullopt;
  ConvergedSettings c = converged_settings_from_json(read_json_file(path, "converged settings"), path.string());
  if (c.test != test) throw InputError(path.string() + ": holds the settings of '" + c.test + "', not '" + test + "'");
  return c;
}

std::vector<std::string> apply_converged_settings(const ConvergedSettings& c, double gauge, double smaller_side,
                                                  const GivenLabFields& given, LabSettings& lab, double& d_mean) {
  std::vector<std::string> lines;
  const auto knob_why = [&](const std::string& name) {
    for (const auto& [n, k] : c.knobs)
      if (n == name)
        return k.value == k.reference
                   ? "the reference itself, nothing cheaper within " + pct(c.tolerance)
                   : pct(k.error) + " from " +
                         (k.reference == 0 ? std::string("the zero-rate limit")
                                           : "the reference " + format_number(k.reference, 4)) +
                         " at " + format_number(k.cost_ratio, 3) + "x fewer particle-steps" +
                         (k.reference == 0 ? " than the slowest fixed rate" : "") +
                         (k.resolved == false ? "; not resolved: " + pct(k.error) + " + 2 standard errors = " +
                                                    pct(k.error + 2 * k.error_se) + " > " +
                                                    pct(std::max(c.tolerance, k.allowance)) +
                                                    ", more seeds needed"
                                              : "");
    return std::string();
  };
  const auto report = [&](const std::string& what, bool kept, const std::string& value, const std::string& name,
                          const std::string& remark = "") {
    lines.push_back(what + " " + value + (kept ? " as given" : "") + " (converged: " + knob_why(name) + ")" + remark);
  };
  if (c.strain_rate) {
    const double speed = *c.strain_rate * gauge;
    if (!given.loading_speed) lab.loading_speed = speed;
    report("loading speed", given.loading_speed,
           given.loading_speed ? format_number(lab.loading_speed, 4) + " m/s (converged " + format_number(speed, 4) + ")"
                               : format_number(speed, 4) + " m/s = strain rate " + format_number(*c.strain_rate, 4) +
                                     " /s x " + format_number(gauge, 4) + " m",
           "loading_speed");
  }
  if (c.loading) {
    const bool kept = given.loading || given.loading_speed;
    if (!kept) lab.loading = *c.loading;
    lines.push_back("loading " + to_string(lab.loading) + (kept ? " as given" : "") + " (converged: " +
                    to_string(*c.loading) + " with the loading speed above)");
  }
  if (c.dt_factor) {
    if (!given.dt_factor) lab.dt_factor = *c.dt_factor;
    report("dt_factor", given.dt_factor, format_number(lab.dt_factor, 3), "dt_factor");
  }
  if (c.local_damping) {
    if (!given.local_damping) lab.local_damping = *c.local_damping;
    report("local_damping", given.local_damping, format_number(lab.local_damping, 3), "local_damping");
  }
  if (c.particles_across) {
    const double d = smaller_side / *c.particles_across;
    if (!given.d_mean) d_mean = d;
    const double across = smaller_side / d_mean;
    const std::string value = "d_mean " + format_number(d_mean * 1e3, 4) + " mm = " + format_number(across, 3) +
                              " across " + format_number(smaller_side, 4) + " m";
    const bool coarser = across < *c.particles_across * (1 - 1e-9);
    report("resolution", given.d_mean, value, "resolution",
           coarser ? "; coarser than the converged " + format_number(*c.particles_across, 3) +
                         " across: expect a resolution error"
                   : "");
  }
  return lines;
}

std::vector<std::string> apply_converged_settings(const ConvergedSettings& c, const LabTestType& test,
                                                  const GivenLabFields& given, LabSettings& lab, nlohmann::json& spec) {
  const SpecimenScale scale = test.scale(spec);
  double d_mean = spec.at("d_mean").get<double>();
  std::vector<std::string> lines = apply_converged_settings(c, scale.gauge, scale.smaller_side, given, lab, d_mean);
  spec["d_mean"] = d_mean;
  spec = test.complete_spec(spec, "converged settings " + c.source);
  return lines;
}

}  // namespace dem::lab
