#include "dem/lab_command.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/errors.hpp"
#include "common/cli_checks.hpp"
#include "common/format.hpp"
#include "common/json_file.hpp"
#include "common/json_object.hpp"
#include "common/paths.hpp"
#include "common/schema_json.hpp"
#include "common/statistics.hpp"
#include "engine/fields/pvd_collection.hpp"
#include "engine/fields/snapshot_pictures.hpp"
#include "engine/fields/vtk_writer.hpp"
#include "engine/lab/converged_settings.hpp"
#include "engine/lab/lab_registry.hpp"
#include "engine/lab/set_assignment.hpp"
#include "engine/lab/outcome_units.hpp"

namespace dem::cli {
namespace {

// The paper's Table 2, DEM column: what Table 1 should give.
struct PaperRow {
  const char* outcome;
  const char* label;
  double value;
  double display;  // divide by this to show
  const char* unit;
};
constexpr PaperRow kTable2[] = {{"E", "Young's modulus E", 0.28e9, 1e9, "GPa"},
                                {"nu", "Poisson ratio nu", 0.29, 1, ""},
                                {"ucs", "UCS", 2.23e6, 1e6, "MPa"},
                                {"tensile", "tensile strength", 0.32e6, 1e6, "MPa"}};

struct LabOptions {
  std::string test;                     // a registry name, or "table2" (ucs and brazilian)
  std::vector<std::uint64_t> seeds{1, 2, 3, 4, 5};
  std::vector<std::string> sets;
  std::string parameters;               // a parameters file
  nlohmann::json parameters_object;     // inline parameters of a scene file
  nlohmann::json spec = nlohmann::json::object();  // spec fields for every test
  std::map<std::string, nlohmann::json> test_spec;  // spec fields for one test (ucs.X, brazilian.X)
  nlohmann::json lab = nlohmann::json::object();
  std::string converged = project_path("campaigns/converged").string();
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int threads = 1;
  std::string cache{kSampleCache};
  std::string snapshots;
  double snapshot_every = 0;  // percent of the strain limit (direct shear); 0: peak and end only
  bool json = false;
};

std::vector<std::string> tests_of(const LabOptions& o) {
  if (o.test == "table2") return {"ucs", "brazilian"};
  return {lab::lab_test(o.test, "dem lab").name};
}

lab::MicroParams load_parameters(const LabOptions& o) {
  lab::MicroParams p;
  if (!o.parameters_object.is_null()) p = lab::micro_params_from_json(o.parameters_object, "scene parameters");
  if (!o.parameters.empty()) {
    p = lab::parameters_file_from_json(read_json_file(o.parameters, "--parameters file"), o.parameters).micro;
  }
  return p;
}

// --set NAME=VALUE (engine/lab/set_assignment.hpp).
void apply_sets(LabOptions& o, lab::MicroParams& p) {
  for (const std::string& text : o.sets) {
    const lab::SetAssignment a = lab::parse_set_assignment(text);
    if (a.micro())
      lab::micro_schema().set_text(p, a.key, a.text, "--set");
    else if (a.group == "lab")
      o.lab[a.key] = a.value();
    else if (a.group == "spec")
      o.spec[a.key] = a.value();
    else
      o.test_spec[a.group][a.key] = a.value();
  }
  lab::validate(p, "parameters");
}

// VTK snapshots listed in DIR/STEM.pvd with the test's abscissa as time (and in the files' field
// data: shear_displacement in m, or strain), the seed; pictures at the peak and the end.
lab::SnapshotHook snapshot_hook(const std::string& dir, const std::string& stem, const std::string& test,
                                std::uint64_t seed) {
  if (dir.empty()) return {};
  std::filesystem::create_directories(dir);
  auto pvd = std::make_shared<fields::PvdCollection>((std::filesystem::path(dir) / (stem + ".pvd")).string());
  const std::string abscissa = lab::lab_test(test, "dem lab").abscissa.name;
  return [dir, stem, pvd, abscissa, seed](const Simulation& sim, const lab::SnapshotPoint& at) {
    const std::string base = (std::filesystem::path(dir) / (stem + "_" + at.label)).string();
    fields::VtkOptions o;
    o.field_values = {{"seed", static_cast<double>(seed)}, {abscissa, at.x}};
    std::vector<std::string> paths = fields::write_snapshot_vtk(sim, base, o).all();
    const bool first = pvd->datasets().empty();
    pvd->add(at.x, paths);
    if (!at.periodic)
      for (auto& png : fields::write_snapshot_pictures(sim, base)) paths.push_back(png);
    if (first) paths.push_back(pvd->path());
    return paths;
  };
}

// One test's spec and lab settings, the converged settings applied to what the user left open.
struct Prepared {
  const lab::LabTestType* type = nullptr;
  nlohmann::json spec;
  lab::LabSettings lab;
  std::vector<std::string> notes;
};

Prepared prepare(const LabOptions& o, const std::string& test, const lab::MicroParams& p) {
  Prepared t;
  t.type = &lab::lab_test(test, "dem lab");
  nlohmann::json given = nlohmann::json::object();
  const auto fields = t.type->spec_fields();
  for (const auto& [k, v] : o.spec.items()) {
    if (std::find(fields.begin(), fields.end(), k) != fields.end() || o.test != "table2") given[k] = v;
  }
  if (auto it = o.test_spec.find(test); it != o.test_spec.end())
    for (const auto& [k, v] : it->second.items()) given[k] = v;
  t.spec = t.type->complete_spec(given, "spec of " + test);
  schema::read_json(lab::lab_settings_schema(), t.lab, o.lab, "lab");
  lab::GivenLabFields g;
  g.loading_speed = o.lab.contains("loading_speed");
  g.loading = o.lab.contains("loading");
  g.dt_factor = o.lab.contains("dt_factor");
  g.local_damping = o.lab.contains("local_damping");
  g.d_mean = given.contains("d_mean");
  if (o.converged != "none") {
    if (const auto c = lab::read_converged_settings(o.converged, test))
      t.notes = lab::apply_converged_settings(*c, *t.type, g, t.lab, t.spec);
    else
      t.notes.push_back("no " + lab::converged_file_name(test) + " in " + o.converged + ": lab defaults");
  } else {
    t.notes.push_back("--converged none: lab defaults where not given");
  }
  t.type->check(p, t.spec, t.lab, test);
  return t;
}

struct RunOutcome {
  std::string test;
  std::uint64_t seed = 0;
  lab::LabResult result;
  std::string error;
};

// Every (test, seed) run, `jobs` at a time, in a fixed order of results.
std::vector<RunOutcome> run_all(const LabOptions& o, const lab::MicroParams& p, const std::vector<Prepared>& tests) {
  std::vector<RunOutcome> out;
  for (const auto& t : tests)
    for (std::uint64_t seed : o.seeds) out.push_back({t.type->name, seed, {}, {}});
  std::mutex m;
  std::size_t next = 0;
  const auto worker = [&] {
    while (true) {
      std::size_t k;
      {
        std::lock_guard lock(m);
        if (next >= out.size()) return;
        k = next++;
      }
      RunOutcome& r = out[k];
      const Prepared& t = *std::find_if(tests.begin(), tests.end(), [&](const Prepared& x) { return x.type->name == r.test; });
      lab::RunContext context;
      context.threads = o.threads;
      context.cache_dir = o.cache;
      context.snapshot = snapshot_hook(o.snapshots, r.test + "_seed" + std::to_string(r.seed), r.test, r.seed);
      context.snapshot_every = o.snapshot_every / 100;
      try {
        r.result = t.type->run(p, t.spec, t.lab, r.seed, context);
      } catch (const std::exception& e) {
        r.error = e.what();
      }
      std::lock_guard lock(m);
      if (!o.json) {
        if (r.error.empty())
          std::cerr << r.test << " seed " << r.seed << ": " << r.result.particles << " particles, " << r.result.bonds
                    << " bonds, " << r.result.steps << " steps, " << format_number(r.result.wall_s, 3) << " s\n";
        else
          std::cerr << r.test << " seed " << r.seed << ": FAILED: " << r.error << "\n";
        for (const auto& w : r.result.warnings) std::cerr << r.test << " seed " << r.seed << ": " << w << "\n";
      }
    }
  };
  std::vector<std::thread> pool;
  const int n = std::max(1, std::min<int>(o.jobs, static_cast<int>(out.size())));
  for (int k = 0; k < n; ++k) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  return out;
}

std::string show_value(const std::string& outcome, double v) {
  return lab::format_outcome(outcome, v, outcome.rfind("failures", 0) == 0 ? 5 : 4);
}

int run(LabOptions& o) {
  lab::MicroParams p = load_parameters(o);
  apply_sets(o, p);
  std::vector<Prepared> tests;
  if (o.snapshot_every > 0 && o.snapshots.empty())
    throw InputError("--snapshot-every " + format_number(o.snapshot_every) + " needs --snapshots DIR (the snapshots go there)");
  for (const std::string& t : tests_of(o)) tests.push_back(prepare(o, t, p));
  if (!o.json)
    for (const auto& t : tests)
      for (const auto& n : t.notes) std::cerr << t.type->name << ": " << n << "\n";

  const std::vector<RunOutcome> runs = run_all(o, p, tests);
  // Per outcome of interest: the values over seeds (failed runs left out, and counted).
  std::vector<std::pair<std::string, std::vector<double>>> values;
  int failed = 0;
  for (const auto& t : tests) {
    std::vector<std::string> names = t.type->key_outcomes;
    for (const char* extra : {"crack_init_stress", "peak_stress", "failures_total", "failures_tension_side",
                              "failures_compression_side"})
      if (std::find(names.begin(), names.end(), extra) == names.end()) names.push_back(extra);
    for (const auto& name : names) {
      std::vector<double> v;
      for (const auto& r : runs)
        if (r.test == t.type->name && r.error.empty() && r.result.outcomes.count(name)) v.push_back(r.result.outcomes.at(name));
      const std::string key = tests.size() > 1 && std::find(t.type->key_outcomes.begin(), t.type->key_outcomes.end(), name) ==
                                                      t.type->key_outcomes.end()
                                  ? t.type->name + "." + name
                                  : name;
      values.emplace_back(key, v);
    }
  }
  for (const auto& r : runs) failed += r.error.empty() ? 0 : 1;

  if (o.json) {
    nlohmann::json props = nlohmann::json::object(), list = nlohmann::json::array();
    for (const auto& [name, v] : values) {
      const SeedStatistics s = seed_statistics(v);
      props[name] = {{"mean", s.mean}, {"sd", s.sd}, {"se", s.se}, {"ci95", s.ci95}, {"n", s.n}};
    }
    for (const auto& r : runs) {
      nlohmann::json j = {{"test", r.test}, {"seed", r.seed}};
      if (!r.error.empty()) {
        j["error"] = r.error;
      } else {
        j["outcomes"] = r.result.outcomes;
        j["particles"] = r.result.particles;
        j["bonds"] = r.result.bonds;
        j["steps"] = r.result.steps;
        j["wall_s"] = r.result.wall_s;
        j["warnings"] = r.result.warnings;
        j["artifacts"] = r.result.artifacts;
      }
      list.push_back(j);
    }
    nlohmann::json settings = nlohmann::json::object();
    for (const auto& t : tests)
      settings[t.type->name] = {{"spec", t.spec}, {"lab", schema::to_json(lab::lab_settings_schema(), t.lab)}};
    std::cout << nlohmann::json{{"test", o.test}, {"parameters", lab::to_json(p)}, {"settings", settings},
                                {"properties", props}, {"runs", list}, {"failed", failed}}
                     .dump()
              << "\n";
    return failed > 0 ? 1 : 0;
  }
  std::printf("%-34s %12s %10s %10s %10s %4s", "outcome", "mean", "sd", "se", "95% +-", "n");
  if (o.test == "table2") std::printf("  %10s %8s", "paper DEM", "error");
  std::printf("\n");
  for (const auto& [name, v] : values) {
    const SeedStatistics s = seed_statistics(v);
    const auto scaled = [&](double x) { return show_value(name.substr(name.find('.') + 1), x); };
    std::printf("%-34s %12s %10s %10s %10s %4zu", name.c_str(), scaled(s.mean).c_str(),
                s.n > 1 ? scaled(s.sd).c_str() : "-", s.n > 1 ? scaled(s.se).c_str() : "-",
                s.n > 1 ? scaled(s.ci95).c_str() : "-", s.n);
    for (const PaperRow& row : kTable2)
      if (o.test == "table2" && name == row.outcome)
        std::printf("  %10s %8s", show_value(name, row.value).c_str(), format_percent(s.mean / row.value - 1, 1).c_str());
    std::printf("\n");
  }
  if (failed > 0) std::fprintf(stderr, "dem lab: %d of %zu runs failed\n", failed, runs.size());
  return failed > 0 ? 1 : 0;
}

void add_common_options(CLI::App* c, LabOptions& o) {
  c->add_option("--seeds", o.seeds, "packing seeds (comma separated)")->delimiter(',');
  c->add_option("--set", o.sets,
                "NAME=VALUE: a micro-parameter (kn=2e8, envelope=closed), spec.X (every test), ucs.X, brazilian.X, "
                "direct_shear.X (one test), lab.X (repeatable)");
  c->add_option("--converged", o.converged, "folder of chosen-<test>.json, or none (lab defaults)");
  c->add_option("--jobs", o.jobs, "runs at once (default: all cores)")->check(CLI::Range(1, 1024));
  c->add_option("--threads", o.threads, "threads inside each run")->check(CLI::Range(1, 1024));
  c->add_option("--cache", o.cache, "sample cache folder ('' for none)");
  c->add_option("--snapshots", o.snapshots, "write VTK and PNG snapshots of the end state into this folder");
  c->add_option("--snapshot-every", o.snapshot_every,
                "direct shear with --snapshots: a VTK snapshot also every PERCENT of the strain limit (0: peak and end only)")
      ->check(number_in(0, 100));
  c->add_flag("--json", o.json, "print one JSON object");
}

// A lab scene file: {"test", "description", "seeds", "parameters": FILE or {...}, "spec": {...},
// "lab": {...}, "snapshots": DIR}; unknown keys are errors.
void read_scene_file(const std::string& path, const nlohmann::json& j, LabOptions& o) {
  JsonObject r(j, path, {"test", "description", "seeds", "parameters", "spec", "lab", "snapshots"});
  if (!r.has("test")) fail_at(r.path("test"), "missing (allowed: table2, " + join_names(lab::lab_test_names()) + ")");
  o.test = r.string("test", "");
  if (o.test != "table2") lab::lab_test(o.test, r.path("test"));
  if (r.has("seeds")) {
    const auto& s = r.at("seeds");
    if (!s.is_array() || s.empty()) fail_at(r.path("seeds"), "expected a non-empty array of seeds");
    o.seeds.clear();
    for (const auto& v : s) {
      if (!v.is_number_unsigned()) fail_at(r.path("seeds"), "seeds are non-negative integers (got " + show(v) + ")");
      o.seeds.push_back(v.get<std::uint64_t>());
    }
  }
  if (r.has("parameters")) {
    if (r.at("parameters").is_string()) o.parameters = r.at("parameters").get<std::string>();
    else o.parameters_object = r.at("parameters");
  }
  for (const char* group : {"spec", "lab"}) {
    if (!r.has(group)) continue;
    if (!r.at(group).is_object()) fail_at(r.path(group), "expected an object of fields");
    (std::string(group) == "spec" ? o.spec : o.lab) = r.at(group);
  }
  o.snapshots = r.string("snapshots", o.snapshots);
}

}  // namespace

std::function<int()> add_run_command(CLI::App& app) {
  auto o = std::make_shared<LabOptions>();
  auto file = std::make_shared<std::string>();
  auto* run_cmd = app.add_subcommand("run", "run a scene file: a lab scene (campaigns/scenes/ucs.json) or an engine scene (docs/scene-file.md)");
  run_cmd->add_option("scene", *file, "scene JSON file")->required();
  add_common_options(run_cmd, *o);
  // Engine scenes (a "particles" key, docs/scene-file.md) are run by the dem_scene library.
  int run_engine_scene_file(const std::string& path, const std::vector<std::string>& sets, bool json);
  return [o, file, run_cmd]() {
    if (!*run_cmd) return -1;
    const nlohmann::json j = read_json_file(*file, "scene file");
    if (j.is_object() && j.contains("particles")) return run_engine_scene_file(*file, o->sets, o->json);
    const std::vector<std::string> sets = o->sets;
    read_scene_file(*file, j, *o);
    o->sets = sets;
    return run(*o);
  };
}

std::function<int()> add_lab_command(CLI::App& app) {
  auto o = std::make_shared<LabOptions>();
  std::vector<std::string> names = lab::lab_test_names();
  auto* lab = app.add_subcommand("lab", "run a virtual lab test over packing seeds: " + join_names(names) +
                                            ", or table2 (ucs and brazilian against the paper's Table 2)");
  names.push_back("table2");
  lab->add_option("test", o->test, join_names(names, " | "))->required()->check(CLI::IsMember(names));
  lab->add_option("--parameters", o->parameters, "micro-parameters JSON (e.g. results/calibrated.json); default Table 1");
  add_common_options(lab, *o);
  return [o, lab]() { return *lab ? run(*o) : -1; };
}

}  // namespace dem::cli
