#include "study/campaign.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <set>

#include "common/errors.hpp"
#include "common/format.hpp"
#include "common/json_file.hpp"
#include "common/json_object.hpp"
#include "common/paths.hpp"
#include "common/schema_json.hpp"
#include "common/stable_hash.hpp"

namespace dem::study {

namespace {

constexpr double kMaxSeed = 9007199254740992.0;  // 2^53: exact in JSON and double
constexpr std::size_t kMaxPlanRuns = 100000;  // plans are built whole; a bigger one is almost surely a typo

[[noreturn]] void input_error(const std::string& where, const std::string& what) {
  throw InputError(with_context(where, what));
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

void check_seed(double s, const std::string& where) {
  if (!(std::isfinite(s) && s >= 0 && s <= kMaxSeed && std::floor(s) == s))
    throw_out_of_range(where, "seed", s, "an integer 0 <= seed <= 2^53");
}

// A seed as written: digits only, at most 2^53 (so that it survives a JSON number exactly).
double parse_seed(const std::string& text, const std::string& where) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || v > static_cast<std::uint64_t>(kMaxSeed))
    throw_out_of_range(where, "seed", text, "an integer 0 <= seed <= 2^53 (9007199254740992)");
  return static_cast<double>(v);
}

// A first check, before the parameters (and their alpha_critical) are known; the test's own
// check (lab::check_alpha) then holds alpha below alpha_critical.
void check_alpha_percent(double a, const std::string& where) {
  if (!(std::isfinite(a) && a >= 0 && a < 100))
    throw_out_of_range(where, "alpha", a, "0 <= alpha < 100 (percent of the bond mass, Eq. 1), and below the parameters' alpha_critical");
}

const lab::LabTestType& test_of(const Scene& s, const std::string& where) { return lab::lab_test(s.test, where); }

// The spec and lab fields of an object ("spec" or "lab" section, or a scale).
void apply_section(Scene& scene, const nlohmann::json& object, FieldGroup group, const std::string& where) {
  const lab::LabTestType& test = test_of(scene, where);
  if (!object.is_object()) input_error(where, "expected an object of fields, not " + show(object));
  if (group == FieldGroup::lab) {
    schema::read_json(lab::lab_settings_schema(), scene.lab, object, where);
    return;
  }
  nlohmann::json spec = scene.spec;
  const auto names = test.spec_fields();
  for (const auto& [key, value] : object.items()) {
    if (std::find(names.begin(), names.end(), key) == names.end()) throw_unknown(where, test.name + " field", key, names);
    spec[key] = value;
  }
  scene.spec = test.complete_spec(spec, where);
}

// The value of an option field: its name as written, once the field knows it.
template <class Field>
nlohmann::json option_value(const Field& f, const std::string& text, const std::string& where) {
  if (f.choice_index(text) < 0) throw_out_of_range(where, f.name, "'" + text + "'", f.allowed());
  return text;
}

// A field's value as written on the command line: a number, or a name.
nlohmann::json dimension_value(const std::string& test, const std::string& name, const std::string& text,
                               const std::string& where) {
  const auto group = field_group(test, name);
  if (group == FieldGroup::micro) {
    const auto& f = lab::micro_schema().field(name, where);
    if (f.kind == schema::Kind::choice) return option_value(f, text, where);
    lab::MicroParams probe;
    lab::micro_schema().set_text(probe, name, text, where);
    return f.get(probe);
  }
  if (group == FieldGroup::lab) {
    const auto& f = lab::lab_settings_schema().field(name, where);
    if (f.kind == schema::Kind::choice) return option_value(f, text, where);
  }
  // Spec fields may be options (choices) too: a text that is not a number stays a name, and
  // the test's own schema judges it when the plan is built.
  try {
    return schema::parse_number(text, with_context(where, name));
  } catch (const InputError&) {
    if (group == FieldGroup::spec) return text;
    throw;
  }
}

}  // namespace

std::string default_campaign_file() { return project_path("campaigns/echelon-alpha.json").string(); }

// ---- scene fields ---------------------------------------------------------------------------------

std::optional<FieldGroup> field_group(const std::string& test, const std::string& name) {
  const auto spec = lab::lab_test(test, "field").spec_fields();
  if (std::find(spec.begin(), spec.end(), name) != spec.end()) return FieldGroup::spec;
  if (lab::lab_settings_schema().has(name)) return FieldGroup::lab;
  if (lab::micro_schema().has(name)) return FieldGroup::micro;
  return std::nullopt;
}

void set_scene_field(Scene& scene, const std::string& name, const nlohmann::json& value, const std::string& where) {
  const auto group = field_group(scene.test, name);
  if (group == FieldGroup::lab) {
    schema::set_json(lab::lab_settings_schema(), scene.lab, name, value, where);
  } else if (group == FieldGroup::spec) {
    apply_section(scene, nlohmann::json{{name, value}}, FieldGroup::spec, where);
  } else {
    throw_unknown(where, "field of " + scene.test, name, dimension_names(scene.test));
  }
}

nlohmann::json scene_json(const Scene& scene) {
  return {{"test", scene.test}, {"spec", scene.spec}, {"lab", schema::to_json(lab::lab_settings_schema(), scene.lab)}};
}

// ---- campaign file -----------------------------------------------------------------------------------

Campaign parse_campaign(const nlohmann::json& j, const std::string& source) {
  const std::string ctx = "campaign " + source;
  JsonObject r(j, ctx, {"name", "description", "test", "spec", "lab", "parameters", "alpha", "seeds", "scales",
                        "default_scale"});
  Campaign c;
  c.source = source;
  if (!r.has("name")) input_error(ctx, "name is missing (it names the campaign in the database and its fields folder)");
  c.name = r.string("name", "");
  const bool dots_only = c.name.find_first_not_of('.') == std::string::npos;
  if (c.name.empty() || c.name.size() > 64 || dots_only || c.name[0] == '.' ||
      !std::all_of(c.name.begin(), c.name.end(),
                   [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.'; }))
    input_error(ctx, "name '" + c.name + "' must be 1 to 64 characters of letters, digits, '-', '_' or '.', not starting with '.'");
  c.description = r.string("description", "");
  c.base.test = lab::lab_test(r.string("test", kDefaultTest), r.path("test")).name;
  c.base.spec = lab::lab_test(c.base.test, ctx).complete_spec(nlohmann::json::object(), ctx);
  if (r.has("spec")) apply_section(c.base, r.at("spec"), FieldGroup::spec, ctx + ": spec");
  if (r.has("lab")) apply_section(c.base, r.at("lab"), FieldGroup::lab, ctx + ": lab");
  const auto sets = [&](const char* group, const char* key) { return r.has(group) && r.at(group).contains(key); };
  c.given.loading_speed = sets("lab", "loading_speed");
  c.given.loading = sets("lab", "loading");
  c.given.dt_factor = sets("lab", "dt_factor");
  c.given.local_damping = sets("lab", "local_damping");
  c.given.d_mean = sets("spec", "d_mean");

  if (r.has("parameters")) {
    const auto& p = r.at("parameters");
    if (p.is_string()) {
      c.parameters.kind = ParameterSource::Kind::file;
      c.parameters.path = p.get<std::string>();
      if (c.parameters.path.empty()) input_error(ctx, "parameters must name a file or be an object, not \"\"");
    } else if (p.is_object()) {
      c.parameters.kind = ParameterSource::Kind::inline_object;
      c.parameters.object = p;
      lab::micro_params_from_json(p, ctx + ": parameters");  // rejects unknown fields and ranges now
    } else {
      input_error(ctx, "parameters must be a file path or an object of micro-parameters, not " + show(p));
    }
  }
  if (r.has("alpha")) {
    const auto& a = r.at("alpha");
    if (!a.is_array() || a.empty()) input_error(ctx, "alpha must be a non-empty array of percentages");
    c.alpha.clear();
    for (const auto& v : a) {
      c.alpha.push_back(json_number(v, ctx + ": alpha[]"));
      check_alpha_percent(c.alpha.back(), ctx);
    }
  }
  if (r.has("seeds")) {
    const auto& s = r.at("seeds");
    if (!s.is_array() || s.empty()) input_error(ctx, "seeds must be a non-empty array of integers");
    c.seeds.clear();
    for (const auto& v : s) {
      const double d = json_number(v, ctx + ": seeds[]");
      if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(kMaxSeed))
        throw_out_of_range(ctx + ": seeds", "seed", v.dump(), "an integer 0 <= seed <= 2^53 (9007199254740992)");
      check_seed(d, ctx + ": seeds");
      c.seeds.push_back(static_cast<std::int64_t>(d));
    }
  }
  if (r.has("scales")) {
    const auto& s = r.at("scales");
    if (!s.is_object()) input_error(ctx, "scales must be an object: scale name -> object of spec fields");
    for (const auto& [name, value] : s.items()) {
      if (name.empty()) input_error(ctx, "a scale name is empty");
      Scene probe = c.base;
      apply_section(probe, value, FieldGroup::spec, ctx + ": scales." + name);
      c.scales[name] = value;
    }
  }
  if (r.has("default_scale")) {
    c.default_scale = r.string("default_scale", "");
  } else if (c.scales.count("quick")) {
    c.default_scale = "quick";
  }
  if (!c.default_scale.empty() && !c.scales.count(c.default_scale)) {
    std::vector<std::string> names;
    for (const auto& [n, v] : c.scales) names.push_back(n);
    input_error(ctx, "default_scale '" + c.default_scale + "' is not one of the scales (" + join_names(names) + ")");
  }
  return c;
}

Campaign load_campaign(const std::string& path) { return parse_campaign(read_json_file(path, "campaign file"), path); }

Scene scaled_scene(const Campaign& c, const std::string& scale) {
  Scene s = c.base;
  if (scale.empty()) return s;
  const auto it = c.scales.find(scale);
  if (it == c.scales.end()) {
    std::vector<std::string> names;
    for (const auto& [n, v] : c.scales) names.push_back(n);
    throw_unknown("campaign " + c.source, "scale", scale, names);
  }
  apply_section(s, it->second, FieldGroup::spec, "campaign " + c.source + ": scales." + scale);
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
  const std::string field = source.explicit_path ? "--parameters" : "campaign parameters";
  std::error_code ec;
  if (!std::filesystem::exists(source.path, ec))
    throw InputError(field + ": file " + source.path + " does not exist; make it with `calibrate " +
                     "campaigns/targets.json`, or run on the paper's Table 1 with --parameters table1");
  const lab::ParametersFile file =
      lab::parameters_file_from_json(read_json_file(source.path, "parameters file"), "parameters file " + source.path);
  if (const std::string result = file.unmet(); !result.empty()) {
    if (!source.accept_unmet)
      throw InputError(field + ": " + source.path + " is a calibration that did not meet its targets (" + result +
                       "); recalibrate, or pass --accept-unmet to run on it anyway");
    r.notice = "running on " + source.path + ", a calibration that did not meet its targets (" + result + ")";
  }
  r.micro = file.micro;
  r.source = source.path;
  return r;
}

// ---- dimensions ---------------------------------------------------------------------------------------

std::vector<std::string> dimension_names(const std::string& test) {
  std::vector<std::string> names = {"alpha", "seed"};
  for (const auto& n : lab::lab_test(test, "dimension").spec_fields())
    if (n != "alpha") names.push_back(n);
  for (const auto& n : lab::lab_settings_schema().names()) names.push_back(n);
  for (const auto& n : lab::micro_schema().names()) names.push_back(n);
  return names;
}

Dimension parse_dimension(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError("sweep dimension '" + text + "' must look like name=v1,v2,... (e.g. alpha=0,5,10,20)");
  Dimension d;
  d.name = trim(text.substr(0, eq));
  if (d.name == "seeds") d.name = "seed";
  const std::string list = text.substr(eq + 1);
  const std::string where = "sweep dimension " + d.name;
  if (trim(list).empty()) input_error(where, "no values given");
  for (const auto& part : split(list, ',')) {
    const std::string t = trim(part);
    nlohmann::json v;
    if (d.name == "alpha" || d.name == "seed") {
      const double x = d.name == "seed" ? parse_seed(t, where) : schema::parse_number(t, where);
      if (d.name == "alpha") check_alpha_percent(x, where);
      v = x;
    } else {
      v = t;  // resolved against the campaign's test in build_plan
    }
    if (std::find(d.values.begin(), d.values.end(), v) != d.values.end()) input_error(where, "value " + t + " is given twice");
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
    out += (out.empty() ? "" : " ") + name + "=" + (value.is_string() ? value.get<std::string>() : format_number(value.get<double>(), 12));
    if (name == "alpha") out += "%";
  }
  return out;
}

std::string run_key(const std::string& scene, const nlohmann::json& params) {
  return stable_hash(scene + "\n" + params.dump());
}

SweepPlan build_plan(const Campaign& campaign, const SweepRequest& request, const std::string& code_version) {
  SweepPlan plan;
  plan.campaign_name = campaign.name;
  plan.test = campaign.base.test;
  const lab::LabTestType& test = lab::lab_test(plan.test, "campaign " + campaign.source);
  plan.scale = request.scale.empty() ? campaign.default_scale : request.scale;
  Scene base = scaled_scene(campaign, plan.scale);
  if (request.converged) {
    lab::GivenLabFields given = campaign.given;
    if (!plan.scale.empty() && campaign.scales.at(plan.scale).contains("d_mean")) given.d_mean = true;
    plan.settings_notes = lab::apply_converged_settings(*request.converged, test, given, base.lab, base.spec);
  } else {
    plan.settings_notes.push_back("no converged settings: loading speed " + format_number(base.lab.loading_speed) +
                                  " m/s, dt_factor " + format_number(base.lab.dt_factor) + ", damping " +
                                  format_number(base.lab.local_damping) + " as in the campaign or the lab defaults");
  }

  ParameterSource source = campaign.parameters;
  if (request.parameters_file == std::string(kTable1Parameters)) {
    source.kind = ParameterSource::Kind::table1;
  } else if (request.parameters_file) {
    source.kind = ParameterSource::Kind::file;
    source.path = *request.parameters_file;
    source.explicit_path = true;
  }
  source.accept_unmet = request.accept_unmet;
  const ResolvedParameters params = resolve_parameters(source);
  plan.parameters_source = params.source;
  plan.notice = params.notice;

  // Product order: alpha, the other dimensions as given, seed. Values are resolved against the
  // campaign's test: numbers for number fields, names for options.
  std::vector<Dimension> dims;
  const auto given = [&](const std::string& name) -> const Dimension* {
    for (const auto& d : request.dimensions)
      if (d.name == name) return &d;
    return nullptr;
  };
  Dimension alpha{"alpha", {}};
  if (given("alpha")) alpha = *given("alpha");
  else
    for (double a : campaign.alpha) alpha.values.emplace_back(a);
  dims.push_back(alpha);
  for (const auto& d : request.dimensions) {
    if (d.name == "alpha" || d.name == "seed") continue;
    if (!field_group(plan.test, d.name))
      throw_unknown("", "sweep dimension", d.name, dimension_names(plan.test));
    Dimension r{d.name, {}};
    for (const auto& v : d.values)
      r.values.push_back(dimension_value(plan.test, d.name, v.get<std::string>(), "sweep dimension " + d.name));
    dims.push_back(r);
  }
  if (given("seed")) {
    dims.push_back(*given("seed"));
  } else {
    Dimension seeds{"seed", {}};
    for (auto s : campaign.seeds) seeds.values.emplace_back(static_cast<double>(s));
    dims.push_back(seeds);
  }
  plan.dimensions = dims;

  // What the campaign row is identified by: the resolved values, not where they came from.
  nlohmann::json scene = scene_json(base);
  scene["spec"].erase("alpha");
  plan.campaign_spec = {{"test", plan.test},   {"scale", plan.scale},   {"code_version", code_version},
                        {"parameters", lab::to_json(params.micro)}, {"spec", scene["spec"]}, {"lab", scene["lab"]}};

  std::size_t total = 1;
  std::string shape;
  for (const auto& d : dims) {
    shape += (shape.empty() ? "" : " x ") + std::to_string(d.values.size()) + " " + d.name;
    total = d.values.size() > kMaxPlanRuns ? kMaxPlanRuns + 1 : std::min(total * d.values.size(), kMaxPlanRuns + 1);
  }
  if (total > kMaxPlanRuns)
    throw InputError("the sweep has more than " + std::to_string(kMaxPlanRuns) + " runs (" + shape +
                     "): sweep fewer values per run of the command");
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
    run.scene = test.name;
    for (std::size_t k = 0; k < dims.size(); ++k) run.coordinates.emplace_back(dims[k].name, dims[k].values[idx[k]]);
    const std::string where = "run " + run.label();
    nlohmann::json spec = run.setup.spec;
    for (const auto& [name, v] : run.coordinates) {
      if (name == "alpha") {
        run.alpha_percent = v.get<double>();
        spec["alpha"] = run.alpha_percent;
      } else if (name == "seed") {
        run.seed = static_cast<std::uint64_t>(v.get<double>());
      } else if (field_group(plan.test, name) == FieldGroup::micro) {
        schema::set_json(lab::micro_schema(), run.micro, name, v, where);
      } else if (field_group(plan.test, name) == FieldGroup::lab) {
        schema::set_json(lab::lab_settings_schema(), run.setup.lab, name, v, where);
      } else {
        spec[name] = v;
      }
    }
    run.setup.spec = test.complete_spec(spec, where);
    test.check(run.micro, run.setup.spec, run.setup.lab, where);

    run.params = {{"test", plan.test},
                  {"spec", run.setup.spec},
                  {"lab", schema::to_json(lab::lab_settings_schema(), run.setup.lab)},
                  {"micro", lab::to_json(run.micro)},
                  {"seed", run.seed},
                  {"code_version", code_version}};
    run.run_key = run_key(run.scene, run.params);
    if (!keys.insert(run.run_key).second) continue;  // e.g. a dimension that repeats the base value
    run.index = plan.runs.size();
    plan.runs.push_back(std::move(run));
  }
  return plan;
}

}  // namespace dem::study
