#include "calibrate/spec.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>

#include "common/errors.hpp"
#include "common/format.hpp"
#include "common/json_file.hpp"
#include "common/json_object.hpp"
#include "common/schema_json.hpp"

namespace dem::calibrate {

using nlohmann::json;
using ObjectReader = JsonObject;

namespace {
[[noreturn]] void fail(const std::string& path, const std::string& what) {
  fail_at(path.empty() ? std::string("spec") : path, what);
}
std::string show(double v) { return format_number(v); }
using dem::show;
// "<path>: must be <rule> (got <value>)".
void require(bool ok, const std::string& path, const std::string& rule, double value) {
  if (!ok) fail(path, "must be " + rule + " (got " + show(value) + ")");
}
}  // namespace

// ---- names -------------------------------------------------------------------------------------

const char* name(Property p) {
  switch (p) {
    case Property::E: return "E";
    case Property::nu: return "nu";
    case Property::ucs: return "ucs";
    case Property::tensile: return "tensile";
  }
  return "?";
}

PropertySource property_source(Property p) {
  switch (p) {
    case Property::E: return {"ucs", "E"};
    case Property::nu: return {"ucs", "nu"};
    case Property::ucs: return {"ucs", "ucs"};
    case Property::tensile: return {"brazilian", "tensile"};
  }
  return {"ucs", "?"};
}

const std::vector<std::string>& calibration_tests() {
  static const std::vector<std::string> tests = {"ucs", "brazilian"};
  return tests;
}

const std::vector<std::uint64_t>& TestSeeds::of(const std::string& test) const {
  const auto it = by_test.find(test);
  return it == by_test.end() ? all : it->second;
}

std::size_t TestSeeds::runs() const {
  std::size_t n = 0;
  for (const auto& test : calibration_tests()) n += of(test).size();
  return n;
}

std::string TestSeeds::text() const {
  if (by_test.empty()) return std::to_string(all.size()) + " packing seeds";
  std::string out;
  for (const auto& test : calibration_tests())
    out += (out.empty() ? "" : ", ") + test + " " + std::to_string(of(test).size());
  return out + " packing seeds";
}

json to_json(const TestSeeds& s) {
  if (s.by_test.empty()) return s.all;
  json j = json::object();
  for (const auto& test : calibration_tests()) j[test] = s.of(test);
  return j;
}

const char* label(Property p) {
  switch (p) {
    case Property::E: return "Young's modulus E";
    case Property::nu: return "Poisson ratio nu";
    case Property::ucs: return "Compressive strength UCS";
    case Property::tensile: return "Tensile strength";
  }
  return "?";
}

Property property_from_name(const std::string& n, const std::string& path) {
  for (Property p : kProperties)
    if (n == name(p)) return p;
  fail(path, "unknown property '" + n + "' (allowed: E, nu, ucs, tensile)");
}

const char* name(Scale s) { return s == Scale::log ? "log" : "linear"; }

const char* name(Algorithm a) {
  switch (a) {
    case Algorithm::bobyqa: return "LN_BOBYQA";
    case Algorithm::sbplx: return "LN_SBPLX";
    case Algorithm::cobyla: return "LN_COBYLA";
    case Algorithm::neldermead: return "LN_NELDERMEAD";
    case Algorithm::global: return "global";
    case Algorithm::gauss_newton: return "gauss-newton";
  }
  return "?";
}

bool is_nlopt(Algorithm a) { return a != Algorithm::global && a != Algorithm::gauss_newton; }

std::string allowed_algorithms() {
  std::string out;
  for (Algorithm a : kAlgorithms) out += (out.empty() ? "" : ", ") + std::string(name(a));
  return out;
}

Algorithm algorithm_from_name(const std::string& n, const std::string& path) {
  for (Algorithm a : kAlgorithms)
    if (n == name(a)) return a;
  fail(path, "unknown algorithm '" + n + "' (allowed: " + allowed_algorithms() + ")");
}

Scale default_scale(const std::string& parameter) {
  const auto* f = lab::micro_schema().find(parameter);
  return f && f->scale == schema::Scale::log ? Scale::log : Scale::linear;
}

nlohmann::json test_spec(const CalibrationSpec& s, const std::string& test) {
  if (test == "ucs") return schema::to_json(lab::ucs_schema(), s.ucs);
  if (test == "brazilian") return schema::to_json(lab::brazilian_schema(), s.brazilian);
  throw std::invalid_argument("calibration runs no lab test '" + test + "'");
}

const lab::LabSettings& lab_settings(const CalibrationSpec& s, const std::string& test) {
  if (test == "ucs") return s.lab_ucs;
  if (test == "brazilian") return s.lab_brazilian;
  throw std::invalid_argument("calibration runs no lab test '" + test + "'");
}

namespace {

bool is_number_param(const std::string& n) {
  const auto* f = lab::micro_schema().find(n);
  return f && f->kind != schema::Kind::choice;
}

std::string known_number_params() {
  std::vector<std::string> names;
  for (const auto& f : lab::micro_schema().fields())
    if (f.kind != schema::Kind::choice) names.push_back(f.name);
  return join_names(names);
}

// ---- sections ----------------------------------------------------------------------------------

std::array<Target, kPropertyCount> parse_targets(const json& j) {
  ObjectReader r(j, "targets", {"E", "nu", "ucs", "tensile"});
  std::array<Target, kPropertyCount> out;
  for (Property p : kProperties) {
    const std::string key = name(p);
    if (!r.has(key)) fail(r.path(key), "missing target (every property needs one: E, nu, ucs, tensile)");
    ObjectReader t(r.at(key), r.path(key), {"value", "tolerance", "weight"});
    Target& target = out[static_cast<int>(p)];
    target.value = t.required_number("value");
    require(target.value > 0, t.path("value"), "a positive number in SI units (Pa, or - for nu)", target.value);
    target.tolerance = t.number("tolerance", target.tolerance);
    require(target.tolerance > 0 && target.tolerance <= 1, t.path("tolerance"), "a relative tolerance in (0, 1]",
            target.tolerance);
    target.weight = t.number("weight", target.weight);
    require(target.weight > 0 && target.weight <= 1e6, t.path("weight"), "a weight in (0, 1e6]", target.weight);
  }
  return out;
}

lab::MicroParams parse_fixed(const json& j) { return lab::micro_params_from_json(j, "fixed"); }

std::vector<FreeParameter> parse_free(const json& j, const json& fixed, const lab::MicroParams& base) {
  if (!j.is_object() || j.empty()) fail("free", "expected a non-empty JSON object {parameter: {min, max, scale}}");
  for (const auto& [key, value] : j.items()) {
    if (!is_number_param(key))
      fail(join_path("free", key), "not a free micro-parameter (a number field: " + known_number_params() + ")");
    if (fixed.contains(key)) fail(join_path("free", key), "is also in \"fixed\"; a parameter is either free or fixed");
  }
  std::vector<FreeParameter> out;
  for (const auto& n : lab::micro_param_names()) {  // coordinate order: the canonical field order
    if (!j.contains(n)) continue;
    ObjectReader r(j.at(n), join_path("free", n), {"min", "max", "scale", "start"});
    FreeParameter f;
    f.name = n;
    f.min = r.required_number("min");
    f.max = r.required_number("max");
    const std::string scale = r.string("scale", name(default_scale(n)));
    if (scale == "log")
      f.scale = Scale::log;
    else if (scale == "linear")
      f.scale = Scale::linear;
    else
      fail(r.path("scale"), "unknown scale '" + scale + "' (allowed: linear, log)");
    if (!(f.min < f.max))
      fail(r.path(), "min (" + show(f.min) + ") must be below max (" + show(f.max) + ")");
    if (f.scale == Scale::log)
      require(f.min > 0, r.path("min"), "positive for scale \"log\" (or use \"scale\": \"linear\")", f.min);
    const bool has_start = r.has("start");
    f.start = r.number("start", lab::get_param(base, n));
    if (!(f.start >= f.min && f.start <= f.max))
      fail(r.path("start"), "must lie within [min, max] = [" + show(f.min) + ", " + show(f.max) + "] (got " +
                                show(f.start) + (has_start ? "" : ", the Table 1 or fixed value; give a start") + ")");
    for (const char* bound : {"min", "max", "start"}) {
      lab::MicroParams probe = base;
      const double v = std::string(bound) == "min" ? f.min : std::string(bound) == "max" ? f.max : f.start;
      const auto& field = lab::micro_schema().field(n, r.path());
      if (!field.accepts(v)) fail(r.path(bound), "outside what the model accepts: allowed " + field.allowed());
      lab::set_param(probe, n, v);
    }
    out.push_back(f);
  }
  return out;
}

// The specimens: samples.ucs and samples.brazilian take the fields of the registry's "ucs" and
// "brazilian" specs; the packing fields (d_mean, size_ratio, void_ratio, thickness) at the top
// of "samples" apply to both. d_mean left open comes from the converged resolution
// (apply_converged_settings) or the 1 mm default.
void parse_samples(const json& j, CalibrationSpec& s) {
  std::vector<std::string> allowed = {"ucs", "brazilian"};
  for (const auto& n : lab::packing_schema().names()) allowed.push_back(n);
  ObjectReader r(j, "samples", allowed);
  json shared = json::object();
  for (const auto& n : lab::packing_schema().names())
    if (r.has(n)) shared[n] = r.at(n);
  json ucs = shared, brazilian = shared;
  if (r.has("ucs")) {
    ObjectReader u(r.at("ucs"), r.path("ucs"), lab::ucs_schema().names());
    ucs.update(u.json());
  }
  if (r.has("brazilian")) {
    ObjectReader b(r.at("brazilian"), r.path("brazilian"), lab::brazilian_schema().names());
    brazilian.update(b.json());
  }
  s.given_ucs.d_mean = ucs.contains("d_mean");
  s.given_brazilian.d_mean = brazilian.contains("d_mean");
  s.ucs = lab::UcsSpec{};
  s.brazilian = lab::BrazilianSpec{};
  schema::read_json(lab::ucs_schema(), s.ucs, ucs, r.path("ucs"));
  schema::read_json(lab::brazilian_schema(), s.brazilian, brazilian, r.path("brazilian"));
}

// Each specimen must be at least 10 mean diameters across (checked again after the converged settings).
void check_sample_sizes(const CalibrationSpec& s) {
  lab::lab_test("ucs", "samples").complete_spec(test_spec(s, "ucs"), "samples.ucs");
  lab::lab_test("brazilian", "samples").complete_spec(test_spec(s, "brazilian"), "samples.brazilian");
}

std::vector<std::uint64_t> parse_seeds(const json& j, const std::string& field = "seeds") {
  std::vector<std::uint64_t> out;
  if (j.is_number_integer()) {  // a count: seeds 1..K
    const auto k = j.get<std::int64_t>();
    require(k >= 1 && k <= 64, field, "a seed count in [1, 64] or a list of seeds", static_cast<double>(k));
    for (std::int64_t i = 1; i <= k; ++i) out.push_back(static_cast<std::uint64_t>(i));
    return out;
  }
  if (!j.is_array() || j.empty() || j.size() > 64)
    fail(field, "expected a list of 1 to 64 packing seeds (non-negative integers) or a count (got " + show(j) + ")");
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string path = field + "[" + std::to_string(i) + "]";
    if (!j[i].is_number_integer() || j[i].get<std::int64_t>() < 0)
      fail(path, "expected a non-negative integer (got " + show(j[i]) + ")");
    const auto seed = j[i].get<std::uint64_t>();
    if (std::find(out.begin(), out.end(), seed) != out.end()) fail(path, "seed " + show(j[i]) + " is listed twice");
    out.push_back(seed);
  }
  return out;
}

// A seed list or count for every test, or an object of them by test ({"ucs": 5, "brazilian":
// [1, ..., 10]}; a test left out of the object gets none). Holdout seeds may be [] (no check).
TestSeeds parse_test_seeds(const json& j, const std::string& field) {
  const bool holdout = field == "holdout_seeds";
  if (holdout && j.is_array() && j.empty()) return TestSeeds{};
  if (!j.is_object()) return TestSeeds{parse_seeds(j, field)};
  ObjectReader r(j, field, calibration_tests());
  TestSeeds out;
  for (const auto& test : calibration_tests()) {
    if (!r.has(test)) fail(r.path(test), "missing: an object of seeds names every test (" + join_names(calibration_tests()) + ")");
    const json& list = r.at(test);
    out.by_test[test] = holdout && list.is_array() && list.empty() ? std::vector<std::uint64_t>{}
                                                                    : parse_seeds(list, r.path(test));
  }
  return out;
}

// "max_seeds": a count for every test, or {"ucs": 12, "brazilian": 24}; each at least the
// test's training seeds and at most 64.
std::map<std::string, std::size_t> parse_max_seeds(const json& j, const TestSeeds& seeds) {
  std::map<std::string, std::size_t> out;
  auto one = [&](const json& v, const std::string& test, const std::string& path) {
    const std::size_t given = seeds.of(test).size();
    if (!v.is_number_integer()) fail(path, "expected a seed count (got " + show(v) + ")");
    const auto n = v.get<std::int64_t>();
    require(n >= static_cast<std::int64_t>(given) && n <= 64, path,
            "a seed count from the " + std::to_string(given) + " training seeds of " + test + " to 64", static_cast<double>(n));
    out[test] = static_cast<std::size_t>(n);
  };
  if (!j.is_object()) {
    for (const auto& test : calibration_tests()) one(j, test, "max_seeds");
    return out;
  }
  ObjectReader r(j, "max_seeds", calibration_tests());
  for (const auto& test : calibration_tests())
    if (r.has(test)) one(r.at(test), test, r.path(test));
  return out;
}

// The knobs a convergence study chooses (loading_speed, dt_factor, local_damping): the "lab"
// section sets them for both tests, its "ucs" / "brazilian" objects for one.
const std::vector<std::string>& knob_names() {
  static const std::vector<std::string> k = {"loading_speed", "dt_factor", "local_damping"};
  return k;
}

void mark_given(const ObjectReader& r, lab::GivenLabFields& given) {
  given.dt_factor = given.dt_factor || r.has("dt_factor");
  given.local_damping = given.local_damping || r.has("local_damping");
  given.loading_speed = given.loading_speed || r.has("loading_speed");
  given.loading = given.loading || r.has("loading");
}

void parse_lab(const json& j, CalibrationSpec& s) {
  std::vector<std::string> allowed = lab::lab_settings_schema().names();
  for (const char* k : {"cache_dir", "ucs", "brazilian"}) allowed.push_back(k);
  ObjectReader r(j, "lab", allowed);
  lab::LabSettings lab = s.lab_ucs;
  schema::read_json(lab::lab_settings_schema(), lab, j, "lab", {"cache_dir", "ucs", "brazilian"});
  s.cache_dir = r.string("cache_dir", s.cache_dir);
  lab::GivenLabFields given;
  mark_given(r, given);
  s.lab_ucs = s.lab_brazilian = lab;
  const bool d_ucs = s.given_ucs.d_mean, d_brazilian = s.given_brazilian.d_mean;
  s.given_ucs = s.given_brazilian = given;
  s.given_ucs.d_mean = d_ucs;
  s.given_brazilian.d_mean = d_brazilian;
  for (auto [key, test, test_given] : {std::tuple{"ucs", &s.lab_ucs, &s.given_ucs},
                                       std::tuple{"brazilian", &s.lab_brazilian, &s.given_brazilian}}) {
    if (!r.has(key)) continue;
    ObjectReader t(r.at(key), r.path(key), knob_names());
    schema::read_json(lab::lab_settings_schema(), *test, t.json(), t.path());
    mark_given(t, *test_given);
  }
}

void parse_algorithm(const json& j, AlgorithmSpec& a) {
  ObjectReader r(j, "algorithm",
                 {"name", "local", "initial_step", "screen_points", "screen_seed", "xtol_abs", "ftol_rel",
                  "jacobian_scale"});
  a.name = algorithm_from_name(r.string("name", name(a.name)), r.path("name"));
  a.local = algorithm_from_name(r.string("local", name(a.local)), r.path("local"));
  if (!is_nlopt(a.local)) {
    std::string nlopt;
    for (Algorithm m : kAlgorithms)
      if (is_nlopt(m)) nlopt += (nlopt.empty() ? "" : ", ") + std::string(name(m));
    fail(r.path("local"), "must be an NLopt local method (allowed: " + nlopt + ")");
  }
  a.initial_step = r.number("initial_step", a.initial_step);
  require(a.initial_step > 0 && a.initial_step <= 1, r.path("initial_step"),
          "a share of each parameter range in (0, 1]", a.initial_step);
  const auto points = r.integer("screen_points", a.screen_points);
  require(points >= 0 && points <= 10000, r.path("screen_points"), "a point count in [0, 10000] (0: automatic)",
          static_cast<double>(points));
  a.screen_points = static_cast<int>(points);
  const auto seed = r.integer("screen_seed", static_cast<std::int64_t>(a.screen_seed));
  require(seed >= 0, r.path("screen_seed"), "a non-negative integer", static_cast<double>(seed));
  a.screen_seed = static_cast<std::uint64_t>(seed);
  a.xtol_abs = r.number("xtol_abs", a.xtol_abs);
  require(a.xtol_abs >= 0 && a.xtol_abs < 1, r.path("xtol_abs"), "a step in normalised coordinates in [0, 1)",
          a.xtol_abs);
  a.ftol_rel = r.number("ftol_rel", a.ftol_rel);
  require(a.ftol_rel >= 0 && a.ftol_rel < 1, r.path("ftol_rel"), "a relative tolerance in [0, 1)", a.ftol_rel);
  a.jacobian_scale = r.number("jacobian_scale", a.jacobian_scale);
  require(a.jacobian_scale >= 0.2 && a.jacobian_scale <= 1, r.path("jacobian_scale"),
          "a share of the sample sizes in [0.2, 1] (1: the fit's samples)", a.jacobian_scale);
}

std::vector<ScalingGroup> default_groups(const std::vector<FreeParameter>& free) {
  const std::vector<std::pair<Property, std::vector<std::string>>> defaults = {
      {Property::E, {"kn", "ks", "bond_modulus"}},
      {Property::nu, {"shear_stiffness_ratio"}},
      {Property::ucs, {"bond_compressive_strength"}},
      {Property::tensile, {"bond_tensile_strength"}}};
  std::vector<ScalingGroup> out;
  for (const auto& [p, names] : defaults) {
    ScalingGroup g{p, {}};
    for (const auto& n : names)
      for (const auto& f : free)
        if (f.name == n) g.parameters.push_back(n);
    if (!g.parameters.empty()) out.push_back(g);
  }
  return out;
}

bool is_free(const std::vector<FreeParameter>& free, const std::string& name) {
  return std::any_of(free.begin(), free.end(), [&](const FreeParameter& f) { return f.name == name; });
}

void parse_scaling(const json& j, const std::vector<FreeParameter>& free, ScalingStart& s) {
  ObjectReader r(j, "scaling_start", {"rounds", "groups"});
  const auto rounds = r.integer("rounds", s.rounds);
  require(rounds >= 0 && rounds <= 5, r.path("rounds"), "a number of rescaling rounds in [0, 5] (0: off)",
          static_cast<double>(rounds));
  s.rounds = static_cast<int>(rounds);
  if (!r.has("groups")) return;
  ObjectReader g(r.at("groups"), r.path("groups"), {"E", "nu", "ucs", "tensile"});
  s.groups.clear();
  std::set<std::string> used;
  for (Property p : kProperties) {
    if (!g.has(name(p))) continue;
    const json& list = g.at(name(p));
    const std::string path = g.path(name(p));
    if (!list.is_array()) fail(path, "expected a list of free parameter names (got " + show(list) + ")");
    ScalingGroup group{p, {}};
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string item = path + "[" + std::to_string(i) + "]";
      if (!list[i].is_string()) fail(item, "expected a parameter name (got " + show(list[i]) + ")");
      const std::string n = list[i].get<std::string>();
      if (!is_free(free, n)) {
        std::string names;
        for (const auto& f : free) names += (names.empty() ? "" : ", ") + f.name;
        fail(item, "'" + n + "' is not a free parameter (free: " + names + ")");
      }
      if (p == Property::nu) {
        // The Poisson rule (calibration.cpp: scaled_start) acts on top of the E group's common
        // factor, so it may name a stiffness the E group also holds.
        if (n != "shear_stiffness_ratio" && n != "ks" && n != "kn")
          fail(item, "the nu group moves Poisson's ratio through shear_stiffness_ratio, ks or kn, not '" + n + "'");
        if (!group.parameters.empty()) fail(item, "the nu group holds one parameter (shear_stiffness_ratio, ks or kn)");
      } else if (!used.insert(n).second) {
        fail(item, "'" + n + "' is in two scaling groups");
      }
      group.parameters.push_back(n);
    }
    if (!group.parameters.empty()) s.groups.push_back(group);
  }
}


void parse_sensitivity(const json& j, CalibrationSpec& s) {
  SensitivitySpec& out = s.sensitivity;
  ObjectReader r(j, "sensitivity", {"when", "step", "trust_steps", "parameters", "seeds"});
  const std::string when = r.string("when", name(out.when));
  if (when == "never") out.when = SensitivityWhen::never;
  else if (when == "unmet") out.when = SensitivityWhen::unmet;
  else if (when == "always") out.when = SensitivityWhen::always;
  else fail(r.path("when"), "must be one of never, unmet, always (got '" + when + "')");
  out.step = r.number("step", out.step);
  require(out.step >= 0.01 && out.step <= 1, r.path("step"), "a relative parameter step in [0.01, 1]", out.step);
  out.trust_steps = r.number("trust_steps", out.trust_steps);
  require(out.trust_steps >= 1 && out.trust_steps <= 20, r.path("trust_steps"), "a number of steps in [1, 20]",
          out.trust_steps);
  if (r.has("seeds")) {
    out.seeds = parse_test_seeds(r.at("seeds"), r.path("seeds"));
    for (const auto& test : calibration_tests())
      for (std::uint64_t seed : out.seeds.of(test)) {
        const auto& holdout = s.holdout_seeds.of(test);
        if (std::find(holdout.begin(), holdout.end(), seed) != holdout.end())
          fail(r.path("seeds"), "seed " + std::to_string(seed) + " is a holdout seed of " + test +
                                    ": the stage's reach step may become the best point, so it must not see them");
      }
  }
  if (!r.has("parameters")) return;
  const json& list = r.at("parameters");
  if (!list.is_array()) fail(r.path("parameters"), "expected a list of parameter names (got " + show(list) + ")");
  out.parameters.clear();
  const std::vector<std::string> names = lab::micro_param_names();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string item = r.path("parameters") + "[" + std::to_string(i) + "]";
    if (!list[i].is_string()) fail(item, "expected a parameter name (got " + show(list[i]) + ")");
    const std::string n = list[i].get<std::string>();
    if (std::find(names.begin(), names.end(), n) == names.end() ||
        lab::micro_schema().field(n, item).kind == schema::Kind::choice)
      fail(item, "'" + n + "' is not a number micro-parameter");
    if (is_free(s.free, n)) fail(item, "'" + n + "' is free already: list the parameters that are not");
    if (std::find(out.parameters.begin(), out.parameters.end(), n) != out.parameters.end())
      fail(item, "'" + n + "' is listed twice");
    out.parameters.push_back(n);
  }
}

void parse_budget(const json& j, Budget& b) {
  ObjectReader r(j, "budget", {"max_evaluations", "max_wall_s", "stop_margin"});
  const auto n = r.integer("max_evaluations", b.max_evaluations);
  require(n >= 1 && n <= 100000, r.path("max_evaluations"), "an evaluation count in [1, 100000]",
          static_cast<double>(n));
  b.max_evaluations = static_cast<int>(n);
  b.max_wall_s = r.number("max_wall_s", b.max_wall_s);
  require(b.max_wall_s >= 0, r.path("max_wall_s"), "a wall time in s, >= 0 (0: no limit)", b.max_wall_s);
  b.stop_margin = r.number("stop_margin", b.stop_margin);
  require(b.stop_margin >= 0 && b.stop_margin <= 3, r.path("stop_margin"),
          "a number of standard errors in [0, 3] (0: stop at the first point within the tolerances)", b.stop_margin);
}

}  // namespace

CalibrationSpec parse_spec(const json& j) {
  ObjectReader r(j, "", {"name", "description", "targets", "free", "fixed", "samples", "seeds", "holdout_seeds", "max_seeds",
                         "lab", "algorithm", "scaling_start", "sensitivity", "budget"});
  CalibrationSpec s;
  s.name = r.string("name", s.name);
  if (s.name.empty()) fail("name", "must not be empty (it names the campaign in the database)");
  s.description = r.string("description", s.description);
  if (!r.has("targets")) fail("targets", "missing (the Table 2 targets E, nu, ucs, tensile)");
  s.targets = parse_targets(r.at("targets"));
  s.fixed = r.has("fixed") ? r.at("fixed") : json::object();
  s.base = parse_fixed(s.fixed);
  if (!r.has("free")) fail("free", "missing (the micro-parameters to calibrate, with bounds)");
  s.free = parse_free(r.at("free"), s.fixed, s.base);
  for (const auto& f : s.free) lab::set_param(s.base, f.name, f.start);
  if (r.has("samples")) parse_samples(r.at("samples"), s);
  if (r.has("seeds")) s.seeds = parse_test_seeds(r.at("seeds"), "seeds");
  if (r.has("holdout_seeds")) s.holdout_seeds = parse_test_seeds(r.at("holdout_seeds"), "holdout_seeds");
  for (const auto& test : calibration_tests()) {
    const auto& training = s.seeds.of(test);
    const auto& holdout = s.holdout_seeds.of(test);
    const std::string field = s.holdout_seeds.by_test.empty() ? "holdout_seeds" : "holdout_seeds." + test;
    for (std::size_t i = 0; i < holdout.size(); ++i)
      if (std::find(training.begin(), training.end(), holdout[i]) != training.end())
        fail(field + "[" + std::to_string(i) + "]", "seed " + std::to_string(holdout[i]) + " is also a training seed of " +
                                                        test + " (\"seeds\"): a holdout seed must be unseen");
  }
  if (r.has("max_seeds")) s.max_seeds = parse_max_seeds(r.at("max_seeds"), s.seeds);
  if (r.has("lab")) parse_lab(r.at("lab"), s);
  for (const std::string& test : calibration_tests())
    lab::lab_test(test, "spec").check(s.base, test_spec(s, test), lab_settings(s, test), "samples." + test);
  check_sample_sizes(s);
  if (r.has("algorithm")) parse_algorithm(r.at("algorithm"), s.algorithm);
  s.scaling.groups = default_groups(s.free);
  if (r.has("scaling_start")) parse_scaling(r.at("scaling_start"), s.free, s.scaling);
  if (r.has("sensitivity")) parse_sensitivity(r.at("sensitivity"), s);
  if (!r.has("sensitivity") || !r.at("sensitivity").contains("parameters"))
    s.sensitivity.parameters = default_sensitivity_candidates(s);
  if (r.has("budget")) parse_budget(r.at("budget"), s.budget);
  if (s.algorithm.jacobian_scale < 1) jacobian_spec(s);  // its samples must be valid too
  return s;
}

CalibrationSpec jacobian_spec(const CalibrationSpec& s) {
  const double f = s.algorithm.jacobian_scale;
  CalibrationSpec out = s;
  out.ucs.width *= f;
  out.ucs.height *= f;
  out.brazilian.diameter *= f;
  out.lab_ucs.loading_speed *= f;
  out.lab_brazilian.loading_speed *= f;
  for (const std::string& test : calibration_tests())
    lab::lab_test(test, "spec").complete_spec(test_spec(out, test),
                                              "algorithm.jacobian_scale = " + format_number(f) + ": samples." + test);
  return out;
}

CalibrationSpec load_spec(const std::string& path) {
  const json j = read_json_file(path, "targets file");
  try {
    return parse_spec(j);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

namespace {
json test_knobs_json(const lab::LabSettings& lab) {
  json all = schema::to_json(lab::lab_settings_schema(), lab), out = json::object();
  for (const auto& k : knob_names()) out[k] = all[k];
  return out;
}
}  // namespace

std::vector<std::string> apply_converged_settings(CalibrationSpec& s,
                                                  const std::optional<lab::ConvergedSettings>& ucs,
                                                  const std::optional<lab::ConvergedSettings>& brazilian) {
  std::vector<std::string> lines;
  const auto apply = [&](const char* test, const std::optional<lab::ConvergedSettings>& c, double gauge,
                         double side, const lab::GivenLabFields& given, lab::LabSettings& lab, double& d_mean) {
    if (!c) {
      lines.push_back(std::string(test) + ": no converged settings, lab defaults (loading speed " +
                      show(lab.loading_speed) + " m/s, dt_factor " + show(lab.dt_factor) + ", damping " +
                      show(lab.local_damping) + ")");
      return;
    }
    for (const auto& line : lab::apply_converged_settings(*c, gauge, side, given, lab, d_mean))
      lines.push_back(std::string(test) + ": " + line);
  };
  apply("ucs", ucs, s.ucs.height, std::min(s.ucs.width, s.ucs.height), s.given_ucs, s.lab_ucs,
        s.ucs.packing.sizes.d_mean);
  apply("brazilian", brazilian, s.brazilian.diameter, s.brazilian.diameter, s.given_brazilian, s.lab_brazilian,
        s.brazilian.packing.sizes.d_mean);
  check_sample_sizes(s);
  return lines;
}

json to_json(const CalibrationSpec& s) {
  json targets = json::object();
  for (Property p : kProperties) {
    const Target& t = s.targets[static_cast<int>(p)];
    targets[name(p)] = {{"value", t.value}, {"tolerance", t.tolerance}, {"weight", t.weight}};
  }
  json free = json::object();
  for (const auto& f : s.free) free[f.name] = {{"min", f.min}, {"max", f.max}, {"scale", name(f.scale)}, {"start", f.start}};
  json groups = json::object();
  for (const auto& g : s.scaling.groups) groups[name(g.property)] = g.parameters;
  json j = {
      {"name", s.name},
      {"description", s.description},
      {"targets", targets},
      {"free", free},
      {"fixed", s.fixed},
      {"samples", {{"ucs", test_spec(s, "ucs")}, {"brazilian", test_spec(s, "brazilian")}}},
      {"seeds", to_json(s.seeds)},
      {"holdout_seeds", to_json(s.holdout_seeds)},
      {"max_seeds", s.max_seeds},
      {"lab",
       {{"ucs", test_knobs_json(s.lab_ucs)},
        {"brazilian", test_knobs_json(s.lab_brazilian)},
        {"stop_fraction", s.lab_ucs.stop_fraction},
        {"max_strain", s.lab_ucs.max_strain},
        {"record_every", s.lab_ucs.record_every},
        {"cache_dir", s.cache_dir}}},
      {"algorithm",
       {{"name", name(s.algorithm.name)},
        {"local", name(s.algorithm.local)},
        {"initial_step", s.algorithm.initial_step},
        {"screen_points", s.algorithm.screen_points},
        {"screen_seed", s.algorithm.screen_seed},
        {"xtol_abs", s.algorithm.xtol_abs},
        {"ftol_rel", s.algorithm.ftol_rel}}},
      {"scaling_start", {{"rounds", s.scaling.rounds}, {"groups", groups}}},
      {"sensitivity",
       {{"when", name(s.sensitivity.when)},
        {"step", s.sensitivity.step},
        {"trust_steps", s.sensitivity.trust_steps},
        {"parameters", s.sensitivity.parameters}}},
      {"budget",
       {{"max_evaluations", s.budget.max_evaluations},
        {"max_wall_s", s.budget.max_wall_s},
        {"stop_margin", s.budget.stop_margin}}},
  };
  if (!s.sensitivity.seeds.empty()) j["sensitivity"]["seeds"] = to_json(s.sensitivity.seeds);
  // Written only when set, so that calibrations stored before it existed keep their identity.
  if (s.algorithm.jacobian_scale != 1) j["algorithm"]["jacobian_scale"] = s.algorithm.jacobian_scale;
  return j;
}

const TestSeeds& sensitivity_seeds(const CalibrationSpec& spec) {
  return spec.sensitivity.seeds.empty() ? spec.seeds : spec.sensitivity.seeds;
}

const char* name(SensitivityWhen w) {
  switch (w) {
    case SensitivityWhen::never: return "never";
    case SensitivityWhen::always: return "always";
    case SensitivityWhen::unmet: break;
  }
  return "unmet";
}

std::vector<std::string> default_sensitivity_candidates(const CalibrationSpec& s) {
  std::vector<std::string> names = {"kn", "ks", "friction", "rolling_coefficient", "spreading_ratio",
                                    "bond_modulus", "bond_compressive_strength",
                                    "bond_tensile_strength", "shear_stiffness_ratio"};
  if (s.base.bonding.contacts == lab::BondContacts::gap) names.push_back("bond_gap");
  if (s.base.bonding.contacts == lab::BondContacts::coordination) names.push_back("bond_coordination");
  std::vector<std::string> out;
  for (const auto& n : names)
    if (!is_free(s.free, n) && lab::get_param(s.base, n) > 0)  // a log-parameter elasticity needs a positive value
      out.push_back(n);
  return out;
}

json identity_json(const CalibrationSpec& s) {
  json j = to_json(s);
  j.erase("budget");
  j.erase("description");
  j.erase("holdout_seeds");  // checked after the fit: changes no evaluation
  j.erase("max_seeds");      // a later stage has its own seeds, hence its own identity
  j.erase("sensitivity");    // measured after the fit: changes no evaluation
  j["lab"].erase("cache_dir");
  return j;
}

}  // namespace dem::calibrate
