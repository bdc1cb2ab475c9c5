#include "cli/lab_command.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "fields/snapshot_pictures.hpp"
#include "fields/vtk_writer.hpp"
#include "lab/macro_tests.hpp"

namespace dem::cli {
namespace {

struct LabOptions {
  std::string test;
  std::vector<std::uint64_t> seeds{1, 2, 3, 4, 5};
  std::vector<std::string> sets;
  std::string parameters;
  nlohmann::json parameters_object;  // inline parameters of a scene file
  double width = 0.05, height = 0.10, diameter = 0.05, d_mean = 1e-3;
  lab::LabSettings settings;
  std::string snapshots;
  bool json = false;
};

lab::MicroParams load_parameters(const LabOptions& o) {
  lab::MicroParams p;
  if (!o.parameters_object.is_null()) p = lab::micro_params_from_json(o.parameters_object, "scene.parameters");
  if (!o.parameters.empty()) {
    std::ifstream in(o.parameters);
    if (!in) throw InputError("--parameters: cannot open '" + o.parameters + "'");
    nlohmann::json j;
    try {
      in >> j;
    } catch (const std::exception& e) {
      throw InputError("--parameters " + o.parameters + ": not JSON (" + e.what() + ")");
    }
    if (j.contains("parameters")) j = j["parameters"];  // a calibrated.json with its metadata
    if (j.contains("calibration")) j.erase("calibration");
    p = lab::micro_params_from_json(j, o.parameters);
  }
  for (const std::string& s : o.sets) {
    const auto [name, v] = lab::parse_assignment(s);
    lab::set_param(p, name, v);
  }
  lab::validate(p);
  return p;
}

struct Stats {
  double mean = 0, scatter = 0;  // sample standard deviation over seeds
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  if (v.size() > 1) {
    for (double x : v) s.scatter += (x - s.mean) * (x - s.mean);
    s.scatter = std::sqrt(s.scatter / static_cast<double>(v.size() - 1));
  }
  return s;
}

lab::SnapshotHook snapshot_hook(const std::string& dir, const std::string& stem) {
  if (dir.empty()) return {};
  std::filesystem::create_directories(dir);
  return [dir, stem](const Simulation& sim, const std::string& label) {
    const std::string base = (std::filesystem::path(dir) / (stem + "_" + label)).string();
    std::vector<std::string> paths = fields::write_snapshot_vtk(sim, base).all();
    for (auto& png : fields::write_snapshot_pictures(sim, base)) paths.push_back(png);
    return paths;
  };
}

int run(const LabOptions& o) {
  const lab::MicroParams p = load_parameters(o);
  lab::SizeDistribution sizes;
  sizes.d_mean = o.d_mean;
  std::map<std::string, std::vector<double>> values;
  nlohmann::json runs = nlohmann::json::array();
  for (std::uint64_t seed : o.seeds) {
    const auto hook = snapshot_hook(o.snapshots, o.test + "_seed" + std::to_string(seed));
    nlohmann::json run = {{"seed", seed}};
    const lab::LabOutcome* out = nullptr;
    lab::UcsResult u;
    lab::BrazilianResult b;
    if (o.test == "ucs") {
      u = lab::run_ucs(p, {o.width, o.height, sizes, 0.20}, o.settings, seed, hook);
      values["E"].push_back(u.youngs_modulus);
      values["nu"].push_back(u.poisson_ratio);
      values["ucs"].push_back(u.ucs);
      run.update({{"E", u.youngs_modulus}, {"nu", u.poisson_ratio}, {"ucs", u.ucs}});
      out = &u;
    } else {
      b = lab::run_brazilian(p, {o.diameter, sizes, 0.20}, o.settings, seed, hook);
      values["tensile"].push_back(b.tensile_strength);
      run.update({{"tensile", b.tensile_strength}, {"peak_force", b.peak_force}});
      out = &b;
    }
    const lab::FailureCounts f = out->curve.empty() ? lab::FailureCounts{} : out->curve.back().failures;
    run.update({{"crack_init_stress", out->crack_init_stress}, {"peak_stress", out->peak_stress},
                {"final_stress", out->final_stress}, {"particles", out->particles}, {"bonds", out->bonds},
                {"steps", out->steps}, {"wall_s", out->wall_s},
                {"failures", {{"tensile", f.tensile}, {"compressive", f.compressive}, {"tst", f.tst}, {"cst", f.cst}}},
                {"artifacts", out->artifacts}, {"inertial_number", out->inertial_number},
                {"warnings", out->warnings}});
    for (const auto& w : out->warnings) std::cerr << o.test << " seed " << seed << ": " << w << "\n";
    runs.push_back(run);
    if (!o.json)
      std::cerr << o.test << " seed " << seed << ": " << out->particles << " particles, " << out->bonds << " bonds, "
                << out->steps << " steps, " << out->wall_s << " s, peak " << out->peak_stress / 1e6 << " MPa\n";
  }
  nlohmann::json summary = nlohmann::json::object();
  for (const auto& [name, v] : values) {
    const Stats s = stats(v);
    summary[name] = {{"mean", s.mean}, {"scatter", s.scatter}};
  }
  if (o.json) {
    std::cout << nlohmann::json{{"test", o.test}, {"properties", summary}, {"runs", runs}}.dump() << "\n";
    return 0;
  }
  std::printf("%-10s %14s %14s  (%zu seeds)\n", "property", "mean", "seed scatter", o.seeds.size());
  for (const auto& [name, v] : values) {
    const Stats s = stats(v);
    const bool pa = name != "nu";
    std::printf("%-10s %14.4g %14.3g %s\n", name.c_str(), pa ? s.mean / 1e6 : s.mean, pa ? s.scatter / 1e6 : s.scatter,
                pa ? "MPa" : "");
  }
  return 0;
}

double number_at(const nlohmann::json& j, const std::string& path) {
  if (!j.is_number()) throw InputError(path + ": expected a number");
  return j.get<double>();
}

// The sample and lab fields a scene file (or --set sample.X / lab.X) may give.
void set_scene_field(LabOptions& o, const std::string& group, const std::string& key, double v) {
  const std::string path = group + "." + key;
  if (group == "sample") {
    if (key == "width") o.width = v;
    else if (key == "height") o.height = v;
    else if (key == "diameter") o.diameter = v;
    else if (key == "d_mean") o.d_mean = v;
    else throw InputError(path + ": unknown sample field (allowed: width, height, diameter, d_mean)");
  } else if (group == "lab") {
    if (key == "loading_speed") o.settings.loading_speed = v;
    else if (key == "dt_factor") o.settings.dt_factor = v;
    else if (key == "local_damping") o.settings.local_damping = v;
    else if (key == "stop_fraction") o.settings.stop_fraction = v;
    else if (key == "bond_gap") o.settings.bond_gap = v;
    else if (key == "max_strain") o.settings.max_strain = v;
    else if (key == "record_every") o.settings.record_every = static_cast<int>(v);
    else if (key == "threads") o.settings.threads = static_cast<int>(v);
    else
      throw InputError(path + ": unknown lab field (allowed: loading_speed, dt_factor, local_damping, stop_fraction, "
                       "bond_gap, max_strain, record_every, threads)");
  } else {
    throw InputError("'" + path + "': unknown group (allowed: sample, lab, or a micro-parameter name)");
  }
}

// A scene file: {"test": "ucs"|"brazilian", "seeds": [...], "parameters": FILE or {...},
// "sample": {...}, "lab": {...}, "snapshots": DIR}; unknown keys are errors.
void read_scene_file(const std::string& path, LabOptions& o) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open scene file '" + path + "'");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw InputError(path + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw InputError(path + ": expected a JSON object");
  for (const auto& [key, value] : j.items()) {
    const std::string where = path + ": " + key;
    if (key == "test") {
      o.test = value.is_string() ? value.get<std::string>() : "";
      if (o.test != "ucs" && o.test != "brazilian") throw InputError(where + ": allowed \"ucs\" or \"brazilian\"");
    } else if (key == "seeds") {
      o.seeds.clear();
      if (!value.is_array() || value.empty()) throw InputError(where + ": expected a non-empty array of seeds");
      for (const auto& s : value) {
        if (!s.is_number_unsigned()) throw InputError(where + ": seeds are non-negative integers");
        o.seeds.push_back(s.get<std::uint64_t>());
      }
    } else if (key == "parameters") {
      if (value.is_string()) o.parameters = value.get<std::string>();
      else o.parameters_object = value;
    } else if (key == "sample" || key == "lab") {
      if (!value.is_object()) throw InputError(where + ": expected an object");
      for (const auto& [k, v] : value.items()) set_scene_field(o, key, k, number_at(v, path + ": " + key + "." + k));
    } else if (key == "snapshots") {
      if (!value.is_string()) throw InputError(where + ": expected a folder name");
      o.snapshots = value.get<std::string>();
    } else if (key != "description") {
      throw InputError(where + ": unknown field (allowed: test, description, seeds, parameters, sample, lab, snapshots)");
    }
  }
  if (o.test.empty()) throw InputError(path + ": test: missing (\"ucs\" or \"brazilian\")");
}

// --set name=value: sample.X and lab.X go to the scene, other names are micro-parameters.
void apply_scene_sets(LabOptions& o) {
  std::vector<std::string> micro;
  for (const std::string& s : o.sets) {
    const auto eq = s.find('='), dot = s.find('.');
    if (eq != std::string::npos && dot != std::string::npos && dot < eq) {
      const auto [name, v] = lab::parse_assignment(s);
      set_scene_field(o, name.substr(0, dot), name.substr(dot + 1), v);
    } else {
      micro.push_back(s);
    }
  }
  o.sets = micro;
}

}  // namespace

std::function<int()> add_run_command(CLI::App& app) {
  auto o = std::make_shared<LabOptions>();
  auto file = std::make_shared<std::string>();
  auto* run_cmd = app.add_subcommand("run", "run a scene file: a lab scene (campaigns/scenes/ucs.json) or an engine scene (docs/scene-file.md)");
  run_cmd->add_option("scene", *file, "scene JSON file")->required()->check(CLI::ExistingFile);
  run_cmd->add_option("--set", o->sets, "override: a micro-parameter (kn=2e8), sample.X or lab.X (repeatable)");
  run_cmd->add_flag("--json", o->json, "print one JSON object");
  // Engine scenes (a "particles" key, docs/scene-file.md) are run by the dem_scene library.
  int run_engine_scene_file(const std::string& path, const std::vector<std::string>& sets, bool json);
  return [o, file, run_cmd]() {
    if (!*run_cmd) return -1;
    {
      std::ifstream in(*file);
      nlohmann::json j;
      try {
        in >> j;
      } catch (const std::exception&) {
        j = nullptr;  // read_scene_file reports it
      }
      if (j.is_object() && j.contains("particles")) return run_engine_scene_file(*file, o->sets, o->json);
    }
    const std::vector<std::string> sets = o->sets;
    o->settings.cache_dir = "results/samples";
    read_scene_file(*file, *o);
    o->sets = sets;
    apply_scene_sets(*o);
    return run(*o);
  };
}

std::function<int()> add_lab_command(CLI::App& app) {
  auto o = std::make_shared<LabOptions>();
  auto* lab = app.add_subcommand("lab", "run a virtual lab test (ucs, brazilian) over packing seeds");
  lab->add_option("test", o->test, "ucs | brazilian")->required()->check(CLI::IsMember({"ucs", "brazilian"}));
  lab->add_option("--seeds", o->seeds, "packing seeds")->delimiter(',');
  lab->add_option("--parameters", o->parameters, "micro-parameters JSON (e.g. results/calibrated.json); default Table 1")
      ->check(CLI::ExistingFile);
  lab->add_option("--set", o->sets, "override a micro-parameter: name=value (repeatable)");
  lab->add_option("--width", o->width, "UCS specimen width (m)");
  lab->add_option("--height", o->height, "UCS specimen height (m)");
  lab->add_option("--diameter", o->diameter, "Brazilian disk diameter (m)");
  lab->add_option("--d-mean", o->d_mean, "mean particle diameter (m)");
  lab->add_option("--speed", o->settings.loading_speed, "platen closing speed (m/s)");
  lab->add_option("--dt-factor", o->settings.dt_factor, "time step as a fraction of the critical step");
  lab->add_option("--damping", o->settings.local_damping, "local damping coefficient");
  lab->add_option("--stop-fraction", o->settings.stop_fraction, "stop once the stress falls below this share of the peak");
  lab->add_option("--threads", o->settings.threads, "OpenMP threads (0: all cores)");
  o->settings.cache_dir = "results/samples";
  lab->add_option("--cache", o->settings.cache_dir, "sample cache folder ('' for none)");
  lab->add_option("--snapshots", o->snapshots, "write VTK and PNG snapshots of the end state into this folder");
  lab->add_flag("--json", o->json, "print one JSON object");
  return [o, lab]() { return *lab ? run(*o) : -1; };
}

}  // namespace dem::cli
