#include "study/campaign.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "core/errors.hpp"
#include "store/stable_hash.hpp"

namespace dem::study {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxSeed = 9007199254740992.0;  // 2^53: exact in JSON and double

std::string num(double v) {
  std::ostringstream o;
  o.precision(12);
  o << v;
  return o.str();
}

template <class Member>
SceneField spec_field(std::string name, std::string unit, double lo, bool lo_open, double hi, bool hi_open,
                      std::string doc, Member member, bool integer = false) {
  SceneField f{std::move(name), "spec", std::move(unit), lo, hi, lo_open, hi_open, integer, std::move(doc), {}, {}};
  f.get = [member](const Scene& s) { return static_cast<double>(member(const_cast<Scene&>(s))); };
  f.set = [member, integer](Scene& s, double v) {
    if (integer)
      member(s) = static_cast<std::remove_reference_t<decltype(member(s))>>(std::llround(v));
    else
      member(s) = static_cast<std::remove_reference_t<decltype(member(s))>>(v);
  };
  return f;
}

template <class Member>
SceneField lab_field(std::string name, std::string unit, double lo, bool lo_open, double hi, bool hi_open,
                     std::string doc, Member member, bool integer = false) {
  SceneField f = spec_field(std::move(name), std::move(unit), lo, lo_open, hi, hi_open, std::move(doc), member, integer);
  f.group = "lab";
  return f;
}

std::string type_name(const nlohmann::json& j) { return j.type_name(); }

[[noreturn]] void input_error(const std::string& context, const std::string& what) {
  throw InputError(context.empty() ? what : context + ": " + what);
}

double require_number(const nlohmann::json& j, const std::string& context, const std::string& field) {
  if (!j.is_number()) input_error(context, field + " must be a number, not " + type_name(j) + " " + j.dump());
  return j.get<double>();
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

bool micro_param_known(const std::string& name) {
  const auto& names = lab::micro_param_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

// Strict number parsing for the command line: the whole text, finite.
double parse_number(const std::string& text, const std::string& context) {
  if (text.empty()) input_error(context, "empty value");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v))
    input_error(context, "'" + text + "' is not a finite number");
  return v;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : text) {
    if (ch == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

void check_alpha_percent(double a, double alpha_critical, const std::string& context) {
  const double hi = alpha_critical * 100.0;
  if (!(std::isfinite(a) && a >= 0.0 && a < hi))
    input_error(context, "alpha = " + num(a) + " is out of range: allowed 0 <= alpha < alpha_cri * 100 = " + num(hi) +
                             " (percent of the bond mass dissolved, paper Eq. 1)");
}

void check_seed(double s, const std::string& context) {
  if (!(std::isfinite(s) && s >= 0 && s <= kMaxSeed && std::floor(s) == s))
    input_error(context, "seed = " + num(s) + " is out of range: allowed an integer 0 <= seed <= 2^53");
}

void apply_fields(Scene& scene, const nlohmann::json& object, const std::string& group, const std::string& context) {
  if (!object.is_object()) input_error(context, group + " must be an object of numbers, not " + type_name(object));
  for (const auto& [key, value] : object.items()) {
    const SceneField* f = find_scene_field(key);
    if (!f || f->group != group) {
      std::vector<std::string> known;
      for (const auto& g : scene_fields())
        if (g.group == group) known.push_back(g.name);
      input_error(context, "unknown field " + group + "." + key + " (known: " + join(known) + ")");
    }
    set_scene_field(scene, key, require_number(value, context, group + "." + key), context + ": " + group);
  }
}

}  // namespace

// ---- scene fields ---------------------------------------------------------------------------------

std::string SceneField::range_text() const {
  std::string lower = std::isfinite(lo) ? num(lo) + (lo_open ? " < " : " <= ") : "";
  std::string upper = std::isfinite(hi) ? (hi_open ? " < " : " <= ") + num(hi) : "";
  std::string text = (integer ? "an integer " : "") + lower + name + upper;
  if (unit != "-") text += " " + unit;
  return text;
}

bool SceneField::in_range(double v) const {
  if (!std::isfinite(v)) return false;
  if (integer && std::floor(v) != v) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

const std::vector<SceneField>& scene_fields() {
  using S = Scene;
  static const std::vector<SceneField> fields = {
      spec_field("width", "m", 0, true, 5, false, "sample width (paper 0.219)", [](S& s) -> double& { return s.spec.width; }),
      spec_field("height", "m", 0, true, 5, false, "sample height (paper 0.131)",
                 [](S& s) -> double& { return s.spec.height; }),
      spec_field("d_mean", "m", 0, true, 0.1, false, "mean particle diameter",
                 [](S& s) -> double& { return s.spec.sizes.d_mean; }),
      spec_field("size_ratio", "-", 1, false, 10, false, "D_max / D_min of the uniform size distribution",
                 [](S& s) -> double& { return s.spec.sizes.size_ratio; }),
      spec_field("void_ratio", "-", 0.1, true, 1, true, "planar void ratio (paper 0.20)",
                 [](S& s) -> double& { return s.spec.void_ratio; }),
      spec_field("normal_stress", "Pa", 0, true, 1e8, false, "constant normal stress (paper 0.1 MPa)",
                 [](S& s) -> double& { return s.spec.normal_stress; }),
      spec_field("joint_count", "-", 0, false, 50, false, "number of echelon joints",
                 [](S& s) -> int& { return s.spec.joint_count; }, true),
      spec_field("joint_inclination_deg", "deg", -90, true, 90, true,
                 "joint angle from the negative x axis, clockwise positive (paper 45)",
                 [](S& s) -> double& { return s.spec.joint_inclination_deg; }),
      spec_field("shear_sense", "-", -1, false, 1, false,
                 "+1: upper half sheared towards +x; -1: towards -x (major principal stress across 45 deg joints)",
                 [](S& s) -> int& { return s.spec.shear_sense; }, true),
      spec_field("joint_length", "m", 0, true, 5, false, "joint length l",
                 [](S& s) -> double& { return s.spec.joint_length; }),
      spec_field("continuity", "-", 0, true, 10, false, "l / e, e the joint spacing along the shear axis (paper 0.6)",
                 [](S& s) -> double& { return s.spec.continuity; }),
      spec_field("joint_thickness_dmin", "-", 0, true, 20, false, "joint layer thickness in D_min (paper 4)",
                 [](S& s) -> double& { return s.spec.joint_thickness_dmin; }),
      spec_field("axis_band", "m", 0, false, 5, false, "half-width of the central band for axis_share (0: automatic)",
                 [](S& s) -> double& { return s.spec.axis_band; }),
      spec_field("residual_window", "m", 0, true, 5, false, "shear displacement over which the residual must be stable",
                 [](S& s) -> double& { return s.spec.residual_window; }),
      spec_field("residual_tolerance", "-", 0, true, 1, true, "relative change that counts as stable",
                 [](S& s) -> double& { return s.spec.residual_tolerance; }),
      lab_field("dt_factor", "-", 0, true, 0.7, false, "time step as a fraction of the critical step",
                [](S& s) -> double& { return s.lab.dt_factor; }),
      lab_field("local_damping", "-", 0, false, 1, true, "local non-viscous damping coefficient",
                [](S& s) -> double& { return s.lab.local_damping; }),
      lab_field("loading_speed", "m/s", 0, true, 10, false, "shear wall speed",
                [](S& s) -> double& { return s.lab.loading_speed; }),
      lab_field("stop_fraction", "-", 0, true, 1, true, "stop after the peak below this share of it",
                [](S& s) -> double& { return s.lab.stop_fraction; }),
      lab_field("bond_gap", "-", 0, false, 0.1, true, "bonds join particles closer than this share of d_mean",
                [](S& s) -> double& { return s.lab.bond_gap; }),
      lab_field("max_strain", "-", 0, true, 0.5, false, "hard stop: shear displacement / width",
                [](S& s) -> double& { return s.lab.max_strain; }),
      lab_field("record_every", "-", 1, false, 100000, false, "steps between curve points",
                [](S& s) -> int& { return s.lab.record_every; }, true),
  };
  return fields;
}

const SceneField* find_scene_field(const std::string& name) {
  for (const auto& f : scene_fields())
    if (f.name == name) return &f;
  return nullptr;
}

void set_scene_field(Scene& scene, const std::string& name, double value, const std::string& context) {
  const SceneField* f = find_scene_field(name);
  if (!f) {
    std::vector<std::string> known;
    for (const auto& g : scene_fields()) known.push_back(g.name);
    input_error(context, "unknown field '" + name + "' (known: " + join(known) + ")");
  }
  if (!f->in_range(value))
    input_error(context, name + " = " + num(value) + " is out of range: allowed " + f->range_text());
  f->set(scene, value);
}

void check_scene(const Scene& scene, const std::string& context) {
  const auto& s = scene.spec;
  if (s.shear_sense == 0) input_error(context, "shear_sense = 0 is not a sense: allowed +1 or -1");
  const double d_max = s.sizes.d_max();
  const double smallest = std::min(s.width, s.height);
  if (smallest < 10 * d_max)
    input_error(context, "the sample (width " + num(s.width) + " m, height " + num(s.height) +
                             " m) must be at least 10 D_max = " + num(10 * d_max) +
                             " m across (d_mean, size_ratio give D_max = " + num(d_max) + " m)");
  if (s.joint_count > 0) {
    const double rad = s.joint_inclination_deg * kPi / 180.0;
    const double spacing = s.joint_length / s.continuity;
    const double span_x = (s.joint_count - 1) * spacing + s.joint_length * std::abs(std::cos(rad));
    const double span_y = s.joint_length * std::abs(std::sin(rad));
    if (span_x >= s.width)
      input_error(context, "the joints do not fit in the width: (joint_count - 1) * joint_length / continuity + "
                           "joint_length * |cos(joint_inclination_deg)| = " +
                               num(span_x) + " m must be < width = " + num(s.width) + " m");
    if (span_y >= s.height)
      input_error(context, "the joints do not fit in the height: joint_length * |sin(joint_inclination_deg)| = " +
                               num(span_y) + " m must be < height = " + num(s.height) + " m");
  }
  if (s.axis_band >= 0.5 * s.height)
    input_error(context, "axis_band = " + num(s.axis_band) + " m must be smaller than height / 2 = " +
                             num(0.5 * s.height) + " m (0: automatic)");
  const double max_displacement = scene.lab.max_strain * s.width;
  if (s.residual_window >= max_displacement)
    input_error(context, "residual_window = " + num(s.residual_window) +
                             " m must be shorter than the largest shear displacement max_strain * width = " +
                             num(max_displacement) + " m");
}

nlohmann::json scene_json(const Scene& scene) {
  nlohmann::json spec = nlohmann::json::object(), lab = nlohmann::json::object();
  for (const auto& f : scene_fields()) {
    const double v = f.get(scene);
    nlohmann::json value = f.integer ? nlohmann::json(static_cast<std::int64_t>(std::llround(v))) : nlohmann::json(v);
    (f.group == "spec" ? spec : lab)[f.name] = value;
  }
  spec["alpha"] = scene.spec.alpha;
  return {{"spec", spec}, {"lab", lab}};
}

// ---- campaign file -----------------------------------------------------------------------------------

Campaign parse_campaign(const nlohmann::json& j, const std::string& source) {
  const std::string ctx = "campaign " + source;
  if (!j.is_object()) input_error(ctx, "expected a JSON object, not " + type_name(j));
  static const std::set<std::string> known = {"name",  "description", "scene", "spec",   "lab",
                                              "parameters", "alpha", "seeds", "scales", "default_scale"};
  for (const auto& [key, value] : j.items()) {
    (void)value;
    if (!known.count(key))
      input_error(ctx, "unknown field '" + key + "' (known: " + join({known.begin(), known.end()}) + ")");
  }
  Campaign c;
  c.source = source;
  if (j.contains("name")) {
    if (!j["name"].is_string()) input_error(ctx, "name must be a string");
    c.name = j["name"].get<std::string>();
    if (c.name.empty() || c.name.size() > 64 ||
        !std::all_of(c.name.begin(), c.name.end(),
                     [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.'; }))
      input_error(ctx, "name '" + c.name + "' must be 1 to 64 characters of letters, digits, '-', '_' or '.'");
  }
  if (j.contains("description")) {
    if (!j["description"].is_string()) input_error(ctx, "description must be a string");
    c.description = j["description"].get<std::string>();
  }
  if (j.contains("scene") && j["scene"] != kScene)
    input_error(ctx, "scene must be \"" + std::string(kScene) + "\" (the only scene of the study), not " + j["scene"].dump());
  if (j.contains("spec")) apply_fields(c.base, j["spec"], "spec", ctx);
  if (j.contains("lab")) apply_fields(c.base, j["lab"], "lab", ctx);
  const auto sets = [&](const char* group, const char* key) { return j.contains(group) && j[group].contains(key); };
  c.given.loading_speed = sets("lab", "loading_speed");
  c.given.dt_factor = sets("lab", "dt_factor");
  c.given.local_damping = sets("lab", "local_damping");
  c.given.d_mean = sets("spec", "d_mean");

  if (j.contains("parameters")) {
    const auto& p = j["parameters"];
    if (p.is_string()) {
      c.parameters.kind = ParameterSource::Kind::file;
      c.parameters.path = p.get<std::string>();
      if (c.parameters.path.empty()) input_error(ctx, "parameters must name a file or be an object, not \"\"");
    } else if (p.is_object()) {
      c.parameters.kind = ParameterSource::Kind::inline_object;
      c.parameters.object = p;
      lab::micro_params_from_json(p, ctx + ": parameters");  // rejects unknown fields and ranges now
    } else {
      input_error(ctx, "parameters must be a file path or an object of micro-parameters, not " + type_name(p));
    }
  }

  if (j.contains("alpha")) {
    const auto& a = j["alpha"];
    if (!a.is_array() || a.empty()) input_error(ctx, "alpha must be a non-empty array of percentages");
    c.alpha.clear();
    for (const auto& v : a) c.alpha.push_back(require_number(v, ctx, "alpha[]"));
    // Checked against alpha_cri once the micro-parameters are known (build_plan).
    for (double v : c.alpha)
      if (!(std::isfinite(v) && v >= 0 && v < 100))
        input_error(ctx, "alpha = " + num(v) + " is out of range: allowed 0 <= alpha < alpha_cri * 100 (percent)");
  }
  if (j.contains("seeds")) {
    const auto& s = j["seeds"];
    if (!s.is_array() || s.empty()) input_error(ctx, "seeds must be a non-empty array of integers");
    c.seeds.clear();
    for (const auto& v : s) {
      const double d = require_number(v, ctx, "seeds[]");
      check_seed(d, ctx + ": seeds");
      c.seeds.push_back(static_cast<std::int64_t>(d));
    }
  }
  if (j.contains("scales")) {
    const auto& s = j["scales"];
    if (!s.is_object()) input_error(ctx, "scales must be an object: scale name -> object of spec fields");
    for (const auto& [name, value] : s.items()) {
      if (name.empty()) input_error(ctx, "a scale name is empty");
      Scene probe = c.base;
      apply_fields(probe, value, "spec", ctx + ": scales." + name);
      c.scales[name] = value;
    }
  }
  if (j.contains("default_scale")) {
    if (!j["default_scale"].is_string()) input_error(ctx, "default_scale must be a string");
    c.default_scale = j["default_scale"].get<std::string>();
  } else if (c.scales.count("quick")) {
    c.default_scale = "quick";
  }
  if (!c.default_scale.empty() && !c.scales.count(c.default_scale)) {
    std::vector<std::string> names;
    for (const auto& [n, v] : c.scales) names.push_back(n);
    input_error(ctx, "default_scale '" + c.default_scale + "' is not one of the scales (" + join(names) + ")");
  }
  for (const auto& [name, value] : c.scales) check_scene(scaled_scene(c, name), ctx + ": scale " + name);
  if (c.scales.empty()) check_scene(c.base, ctx);
  return c;
}

Campaign load_campaign(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("campaign file " + path + " cannot be read (does it exist?)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in, nullptr, true, /*ignore_comments=*/false);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError("campaign file " + path + " is not valid JSON: " + e.what());
  }
  return parse_campaign(j, path);
}

Scene scaled_scene(const Campaign& c, const std::string& scale) {
  Scene s = c.base;
  if (scale.empty()) return s;
  const auto it = c.scales.find(scale);
  if (it == c.scales.end()) {
    std::vector<std::string> names;
    for (const auto& [n, v] : c.scales) names.push_back(n);
    throw InputError("scale '" + scale + "' is not defined in campaign " + c.source + " (allowed: " +
                     (names.empty() ? std::string("none") : join(names)) + ")");
  }
  const nlohmann::json& o = it->second;
  const double base_width = s.spec.width;
  apply_fields(s, o, "spec", "campaign " + c.source + ": scales." + scale);
  if (o.contains("width")) {
    const double factor = s.spec.width / base_width;
    if (!o.contains("joint_length")) s.spec.joint_length *= factor;
    if (!o.contains("residual_window")) s.spec.residual_window *= factor;
  }
  return s;
}

// ---- parameters -------------------------------------------------------------------------------------

ResolvedParameters resolve_parameters(const ParameterSource& source) {
  ResolvedParameters r;
  switch (source.kind) {
    case ParameterSource::Kind::table1:
      r.source = "Table 1 defaults";
      return r;
    case ParameterSource::Kind::inline_object:
      r.micro = lab::micro_params_from_json(source.object, "campaign parameters");
      r.source = "inline";
      return r;
    case ParameterSource::Kind::file: break;
  }
  std::error_code ec;
  if (!std::filesystem::exists(source.path, ec)) {
    if (source.explicit_path)
      throw InputError("--parameters: file " + source.path + " does not exist");
    r.source = "Table 1 defaults";
    r.notice = "parameters file " + source.path + " not found: using the Table 1 defaults of the paper";
    return r;
  }
  std::ifstream in(source.path);
  if (!in) throw InputError("parameters file " + source.path + " cannot be read");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError("parameters file " + source.path + " is not valid JSON: " + e.what());
  }
  if (j.is_object() && j.contains("parameters") && j["parameters"].is_object()) j = j["parameters"];
  r.micro = lab::micro_params_from_json(j, "parameters file " + source.path);
  r.source = source.path;
  return r;
}

// ---- dimensions ---------------------------------------------------------------------------------------

std::vector<std::string> dimension_names() {
  std::vector<std::string> names = {"alpha", "seed"};
  for (const auto& f : scene_fields()) names.push_back(f.name);
  for (const auto& n : lab::micro_param_names())
    if (n != "alpha") names.push_back(n);
  return names;
}

Dimension parse_dimension(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError("sweep dimension '" + text + "' must look like name=v1,v2,... (e.g. alpha=0,5,10,20)");
  Dimension d;
  d.name = trim(text.substr(0, eq));
  if (d.name == "seeds") d.name = "seed";
  const std::string ctx = "sweep dimension " + d.name;
  if (d.name == "alpha" || d.name == "seed") {
  } else if (find_scene_field(d.name)) {
  } else if (micro_param_known(d.name)) {
  } else {
    throw InputError("unknown sweep dimension '" + d.name + "' (allowed: " + join(dimension_names()) + ")");
  }
  const std::string list = text.substr(eq + 1);
  if (trim(list).empty()) input_error(ctx, "no values given");
  std::set<double> seen;
  for (const auto& part : split(list, ',')) {
    const double v = parse_number(trim(part), ctx);
    if (!seen.insert(v).second) input_error(ctx, "value " + num(v) + " is given twice");
    if (d.name == "seed") check_seed(v, ctx);
    if (d.name == "alpha" && !(v >= 0 && v < 100))
      input_error(ctx, "alpha = " + num(v) + " is out of range: allowed 0 <= alpha < alpha_cri * 100 (percent)");
    if (const SceneField* f = find_scene_field(d.name); f && !f->in_range(v))
      input_error(ctx, d.name + " = " + num(v) + " is out of range: allowed " + f->range_text());
    d.values.push_back(v);
  }
  return d;
}

std::vector<Dimension> parse_dimensions(const std::vector<std::string>& texts) {
  std::vector<Dimension> out;
  for (const auto& t : texts) {
    Dimension d = parse_dimension(t);
    for (const auto& e : out)
      if (e.name == d.name) throw InputError("sweep dimension " + d.name + " is given twice");
    out.push_back(std::move(d));
  }
  return out;
}

// ---- plan ---------------------------------------------------------------------------------------------

std::string RunPlan::label() const {
  std::string out;
  for (const auto& [name, value] : coordinates) {
    out += (out.empty() ? "" : " ") + name + "=" + num(value);
    if (name == "alpha") out += "%";
  }
  return out;
}

std::string run_key(const std::string& scene, const nlohmann::json& params) {
  return store::stable_hash(scene + "\n" + params.dump());
}

SweepPlan build_plan(const Campaign& campaign, const SweepRequest& request, const std::string& code_version,
                     const PlanValidator& validate) {
  SweepPlan plan;
  plan.campaign_name = campaign.name;
  plan.scale = request.scale.empty() ? campaign.default_scale : request.scale;
  Scene base = scaled_scene(campaign, plan.scale);
  if (request.converged) {
    lab::GivenLabFields given = campaign.given;
    if (!plan.scale.empty() && campaign.scales.at(plan.scale).contains("d_mean")) given.d_mean = true;
    // Strain rate = shear speed / box height, resolution = particles across the height.
    plan.settings_notes = lab::apply_converged_settings(*request.converged, base.spec.height,
                                                        std::min(base.spec.width, base.spec.height), given,
                                                        base.lab, base.spec.sizes.d_mean);
    check_scene(base, "converged settings " + request.converged->source);
  } else {
    plan.settings_notes.push_back("no converged settings: loading speed " + num(base.lab.loading_speed) +
                                  " m/s, dt_factor " + num(base.lab.dt_factor) + ", damping " +
                                  num(base.lab.local_damping) + " as in the campaign or the lab defaults");
  }

  ParameterSource source = campaign.parameters;
  if (request.parameters_file) {
    source.kind = ParameterSource::Kind::file;
    source.path = *request.parameters_file;
    source.explicit_path = true;
  }
  const ResolvedParameters params = resolve_parameters(source);
  plan.parameters_source = params.source;
  plan.notice = params.notice;

  // Product order: alpha, the other dimensions as given, seed.
  std::vector<Dimension> dims;
  const auto given = [&](const std::string& name) -> const Dimension* {
    for (const auto& d : request.dimensions)
      if (d.name == name) return &d;
    return nullptr;
  };
  dims.push_back(given("alpha") ? *given("alpha") : Dimension{"alpha", campaign.alpha});
  for (const auto& d : request.dimensions)
    if (d.name != "alpha" && d.name != "seed") dims.push_back(d);
  if (given("seed")) {
    dims.push_back(*given("seed"));
  } else {
    Dimension seeds{"seed", {}};
    for (auto s : campaign.seeds) seeds.values.push_back(static_cast<double>(s));
    dims.push_back(seeds);
  }
  plan.dimensions = dims;

  nlohmann::json micro_base = lab::to_json(params.micro);
  micro_base.erase("alpha");
  // What the campaign row is identified by: the resolved values, not where they came from.
  plan.campaign_spec = {{"scene", kScene}, {"scale", plan.scale}, {"code_version", code_version},
                        {"parameters", micro_base}};
  {
    nlohmann::json sj = scene_json(base);
    sj["spec"].erase("alpha");
    plan.campaign_spec["spec"] = sj["spec"];
    plan.campaign_spec["lab"] = sj["lab"];
  }

  std::size_t total = 1;
  for (const auto& d : dims) total *= d.values.size();
  std::set<std::string> keys;
  std::vector<std::size_t> idx(dims.size(), 0);
  for (std::size_t n = 0; n < total; ++n) {
    // Decode n into one index per dimension, last fastest.
    std::size_t rest = n;
    for (std::size_t k = dims.size(); k-- > 0;) {
      idx[k] = rest % dims[k].values.size();
      rest /= dims[k].values.size();
    }
    RunPlan run;
    run.setup = base;
    run.micro = params.micro;
    run.scale = plan.scale;
    std::string ctx;
    for (std::size_t k = 0; k < dims.size(); ++k) {
      const double v = dims[k].values[idx[k]];
      run.coordinates.emplace_back(dims[k].name, v);
    }
    ctx = "run " + run.label();
    for (const auto& [name, v] : run.coordinates) {
      if (name == "alpha") {
        run.alpha_percent = v;
      } else if (name == "seed") {
        run.seed = static_cast<std::uint64_t>(v);
      } else if (find_scene_field(name)) {
        set_scene_field(run.setup, name, v, ctx);
      } else {
        try {
          lab::set_param(run.micro, name, v);
          lab::validate(run.micro);
        } catch (const InputError& e) {
          input_error(ctx, e.what());
        }
      }
    }
    check_alpha_percent(run.alpha_percent, run.micro.contact.bond.alpha_critical, ctx);
    run.setup.spec.alpha = run.alpha_percent / 100.0;
    run.micro.contact.bond.alpha = run.setup.spec.alpha;
    try {
      lab::validate(run.micro);
    } catch (const InputError& e) {
      input_error(ctx, e.what());
    }
    check_scene(run.setup, ctx);

    const nlohmann::json sj = scene_json(run.setup);
    run.params = {{"spec", sj["spec"]},
                  {"lab", sj["lab"]},
                  {"micro", lab::to_json(run.micro)},
                  {"alpha_percent", run.alpha_percent},
                  {"seed", run.seed},
                  {"code_version", code_version}};
    run.run_key = run_key(run.scene, run.params);
    if (validate) {
      try {
        validate(run);
      } catch (const InputError& e) {
        input_error(ctx, e.what());
      }
    }
    if (!keys.insert(run.run_key).second) continue;  // e.g. a dimension that repeats the base value
    run.index = plan.runs.size();
    plan.runs.push_back(std::move(run));
  }
  return plan;
}

}  // namespace dem::study
