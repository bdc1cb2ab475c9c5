#include "dem/converge_command.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "common/json_file.hpp"
#include "common/paths.hpp"
#include "common/stop_signals.hpp"
#include "converge/chart.hpp"
#include "converge/convergence.hpp"
#include "engine/lab/quasi_static.hpp"
#include "converge/runner.hpp"
#include "converge/stability.hpp"
#include "converge/sweep.hpp"
#include "common/errors.hpp"
#include "engine/core/model_version.hpp"
#include "engine/lab/converged_settings.hpp"
#include "engine/lab/lab_registry.hpp"
#include "engine/lab/micro_params.hpp"
#include "engine/lab/set_assignment.hpp"
#include "store/results_db.hpp"

namespace dem::cli {
namespace {

struct ConvergeOptions {
  std::string scene;
  std::string knob;
  std::vector<double> values;
  std::vector<std::uint64_t> seeds{1, 2};
  std::optional<double> reference;
  std::string db = "results/dem.sqlite";
  std::string out = "results/convergence";
  std::string cache{kSampleCache};
  double tolerance = 0.02;
  double max_dt_factor = converge::kMaxChosenDtFactor;
  double threshold = lab::kQuasiStaticInertialNumber;
  std::vector<std::string> sets;  // --set NAME=VALUE on the base
  std::vector<std::string> loadings;  // --loading: lab.loading names, each a series
  std::vector<std::string> outcomes;  // --outcomes: measured in place of the test's convergence outcomes
  std::string keep;                   // choose --keep: earlier chosen file for knobs without data
  bool json = false, no_chart = false;
  // choose / chart
  std::vector<std::string> references;  // knob=value
  std::string png;
  // stability
  std::int64_t steps = 20000;
  std::vector<double> dampings{0.0, 0.7};
  bool large = false;
  std::vector<std::string> only;
};

void write_json_file(const std::string& path, const nlohmann::json& j) {
  const std::filesystem::path p(path);
  if (!p.parent_path().empty()) std::filesystem::create_directories(p.parent_path());
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw std::runtime_error("cannot write " + tmp);
    f << j.dump(2) << "\n";
  }
  std::filesystem::rename(tmp, path);
}

std::map<converge::Knob, double> parse_references(const std::vector<std::string>& refs) {
  std::map<converge::Knob, double> out;
  for (const std::string& r : refs) {
    const auto eq = r.find('=');
    if (eq == std::string::npos) throw InputError("--reference '" + r + "': expected knob=value");
    double v = 0;
    try {
      v = std::stod(r.substr(eq + 1));
    } catch (const std::exception&) {
      throw InputError("--reference " + r + ": '" + r.substr(eq + 1) + "' is not a number");
    }
    out[converge::parse_knob(r.substr(0, eq))] = v;
  }
  return out;
}

// "ucs: error (max of E, nu, ucs, crack_init_stress) vs cost": the outcomes measured (the
// specimen is the study's base: the small default or what --set made it).
std::string chart_title(const std::string& test, const std::vector<std::string>& outcomes) {
  const std::vector<std::string> measured = converge::outcomes_of_interest(test, outcomes);
  return test + ": error (" + (measured.size() > 1 ? "max of " : "") + join_names(measured) + ") vs cost";
}

std::vector<std::string> charts(const std::vector<converge::KnobSummary>& all, const ConvergeOptions& o,
                                const std::string& test) {
  const std::string stem =
      o.png.empty() ? (std::filesystem::path(o.out) / ("convergence-" + test)).string() : o.png;
  return converge::write_convergence_charts(all, o.tolerance, chart_title(test, o.outcomes), stem);
}

// --set NAME=VALUE on the base (engine/lab/set_assignment.hpp): a micro-parameter, lab.X, or
// spec.X / <test>.X of the test studied.
void apply_sets(const std::vector<std::string>& sets, converge::BaseSpec& base) {
  bool spec_set = false;
  for (const std::string& text : sets) {
    const lab::SetAssignment a = lab::parse_set_assignment(text);
    if (a.micro()) {
      lab::micro_schema().set_text(base.params, a.key, a.text, "--set");
    } else if (a.group == "lab") {
      lab::lab_settings_schema().set_text(base.settings, a.key, a.text, "--set lab");
    } else if (a.group == "spec" || a.group == base.test) {
      base.spec[a.key] = a.value();
      spec_set = true;
    } else {
      throw InputError("--set " + a.group + "." + a.key + ": this study runs the " + base.test + " test (use " +
                       base.test + "." + a.key + ")");
    }
  }
  if (spec_set) base.spec = lab::lab_test(base.test, "--set").complete_spec(base.spec, "--set " + base.test);
  lab::validate(base.params, "--set");
}

int run_study(const ConvergeOptions& o) {
  if (o.scene.empty())
    throw InputError("dem converge: give a test (" + join_names(lab::lab_test_names()) + ") or choose/chart/stability");
  if (o.knob.empty()) throw InputError("dem converge " + o.scene + ": --knob is required");
  if (o.values.empty()) throw InputError("dem converge " + o.scene + ": --values is required");
  const std::string scene = o.scene;
  const converge::Knob knob = converge::parse_knob(o.knob);
  converge::SweepRequest req;
  req.base = converge::default_base(scene);
  apply_sets(o.sets, req.base);
  req.base.cache_dir = o.cache;
  req.knob = knob;
  req.values = o.values;
  req.seeds = o.seeds;
  req.loadings = o.loadings;
  if (!o.loadings.empty() && knob != converge::Knob::loading_speed)
    throw InputError("--loading: compares loading controls in a loading_speed study, not in a " + o.knob +
                     " study (use --set lab.loading=NAME for the base)");

  // Refuse bad values, loading and outcome names before touching the DB.
  converge::outcomes_of_interest(scene, o.outcomes);
  for (double v : req.values) converge::apply_knob(req.base, knob, v, 1);
  for (const std::string& l : req.loadings) converge::apply_knob(req.base, knob, req.values.front(), 1, l);
  store::ResultsDb db(o.db);
  // A signal stops the sweep between runs (the one running finishes and is recorded); only
  // here, so that Ctrl-C still ends `dem lab` and `dem run` at once.
  install_stop_handlers("dem converge");
  const converge::SweepReport rep =
      converge::run_sweep(db, req, converge::run_lab_test, o.json ? nullptr : &std::cerr, results_version(),
                          &stop_requested());
  std::map<converge::Knob, double> refs;
  if (o.reference) refs[knob] = *o.reference;
  const std::vector<converge::KnobSummary> all = converge::summarize_test(db, scene, refs, o.outcomes);
  const converge::KnobSummary* mine = nullptr;
  for (const auto& s : all)
    if (s.campaign_id == rep.campaign_id) mine = &s;
  std::vector<std::string> paths;
  if (!o.no_chart) paths = charts(all, o, scene);
  nlohmann::json summary = mine ? converge::to_json(*mine) : nlohmann::json();
  write_json_file((std::filesystem::path(o.out) / ("convergence-" + o.scene + "-" + o.knob + ".json")).string(), summary);
  if (o.json) {
    std::cout << nlohmann::json{{"campaign_id", rep.campaign_id}, {"ran", rep.ran},       {"skipped", rep.skipped},
                                {"failed", rep.failed},           {"busy", rep.busy},     {"warnings", rep.warnings},
                                {"summary", summary},             {"charts", paths}}
                     .dump()
              << "\n";
  } else {
    std::printf("%d runs done, %d already complete, %d failed, %d busy (database %s)\n", rep.ran, rep.skipped,
                rep.failed, rep.busy, o.db.c_str());
    if (mine) std::printf("%s", converge::format_summary(*mine).c_str());
    for (const std::string& w : rep.warnings) std::printf("%s\n", w.c_str());
    for (const std::string& p : paths) std::printf("chart: %s\n", p.c_str());
  }
  if (rep.stopped > 0) {
    std::fprintf(stderr, "dem converge: stopped with %d runs left; the same command runs them\n", rep.stopped);
    return stop_exit_code();
  }
  return rep.failed > 0 ? 1 : 0;
}

int run_choose(const ConvergeOptions& o) {
  const std::string& scene = o.scene;
  converge::outcomes_of_interest(scene, o.outcomes);
  store::ResultsDb db(o.db, store::Mode::read_only);
  const auto summaries =
      converge::latest_per_knob(converge::summarize_test(db, scene, parse_references(o.references), o.outcomes));
  if (summaries.empty())
    throw InputError("dem converge choose " + o.scene + ": no convergence runs of this scene in " + o.db +
                     " (run `dem converge " + o.scene + " --knob ... --values ...` first)");
  const converge::ChosenSettings chosen =
      converge::choose_settings(scene, summaries, o.tolerance, converge::default_base(scene).scale().smaller_side,
                                o.max_dt_factor);
  nlohmann::json j = converge::to_json(chosen);
  if (!o.keep.empty()) j = converge::keep_unstudied_knobs(j, read_json_file(o.keep, "chosen settings"), o.keep);
  const std::string path = (std::filesystem::path(o.out) / lab::converged_file_name(o.scene)).string();
  write_json_file(path, j);
  if (o.json) {
    std::cout << j.dump() << "\n";
    return 0;
  }
  for (const auto& s : summaries) std::printf("%s\n", converge::format_summary(s).c_str());
  // From the file written, so that the knobs kept from --keep show as they are applied.
  std::printf("chosen for %s within %.3g%%: loading_speed %.4g m/s (%s loading), dt_factor %.3g, local_damping %.3g, "
              "d_mean %.4g m (%.3g across)\n",
              o.scene.c_str(), 100 * o.tolerance, j.at("loading_speed").get<double>(),
              j.at("loading").get<std::string>().c_str(), j.at("dt_factor").get<double>(),
              j.at("local_damping").get<double>(), j.at("d_mean").get<double>(), j.at("particles_across").get<double>());
  std::printf("why: %s\nwritten: %s\n", j.at("why").get<std::string>().c_str(), path.c_str());
  return 0;
}

int run_chart(const ConvergeOptions& o) {
  const std::string& scene = o.scene;
  converge::outcomes_of_interest(scene, o.outcomes);
  store::ResultsDb db(o.db, store::Mode::read_only);
  const auto all = converge::summarize_test(db, scene, parse_references(o.references), o.outcomes);
  if (all.empty()) throw InputError("dem converge chart " + o.scene + ": no convergence runs of this scene in " + o.db);
  for (const auto& s : all) std::printf("%s\n", converge::format_summary(s).c_str());
  for (const std::string& p : charts(all, o, scene)) std::printf("chart: %s\n", p.c_str());
  return 0;
}

int run_inertial(const ConvergeOptions& o) {
  store::ResultsDb db(o.db, store::Mode::read_only);
  std::vector<converge::KnobSummary> rates;
  for (const std::string& sc : lab::lab_test_names()) {
    for (const auto& s : converge::latest_per_knob(converge::summarize_test(db, sc)))
      if (s.knob == converge::Knob::loading_speed) rates.push_back(s);
  }
  if (rates.empty()) throw InputError("dem converge inertial: no loading_speed studies in " + o.db);
  const std::string path =
      o.png.empty() ? (std::filesystem::path(o.out) / "convergence-inertial.png").string() : o.png + ".png";
  if (!std::filesystem::path(path).parent_path().empty())
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  plot::write_chart_png(converge::error_vs_inertial_chart(rates, o.tolerance, o.threshold,
                                                          "Loading rate: error against the inertial number"),
                        path, 800, 520);
  std::printf("%-10s %10s %-12s %12s %10s\n", "scene", "speed m/s", "loading", "I", "error");
  for (const auto& s : rates)
    for (const auto& st : s.settings)
      std::printf("%-10s %10.4g %-12s %12.3g %9.2f%%%s\n", s.test.c_str(), st.value, st.extrapolated ? "zero-rate" : st.loading.c_str(),
                  st.mean.count("inertial_number") ? st.mean.at("inertial_number") : NAN, 100 * st.error,
                  st.reference ? "  (reference)" : "");
  std::printf("chart: %s\n", path.c_str());
  return 0;
}

int run_stability(const ConvergeOptions& o) {
  nlohmann::json curves = nlohmann::json::array();
  converge::ProbeOptions po;
  po.steps = o.steps;
  if (!o.json)
    std::printf("%-16s %13s %12s %12s %14s %10s %12s\n", "scene", "local_damping", "t_c (s)", "last stable",
                "first unstable", "f_fail", "margin of 0.2");
  for (const converge::StabilityScene& sc : converge::standard_scenes(o.cache, o.large)) {
    if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), sc.name) == o.only.end()) continue;
    for (double d : o.dampings) {
      const converge::StabilityCurve c = converge::stability_curve(sc, d, converge::default_factor_grid(), 0.01, po);
      curves.push_back(converge::to_json(c));
      if (!o.json) {
        std::printf("%-16s %13.2f %12.4g %12.3f %14s %10s %12s\n", c.scene.c_str(), d, c.critical_step, c.last_stable,
                    c.first_unstable > 0 ? std::to_string(c.first_unstable).substr(0, 5).c_str() : "> grid",
                    c.first_unstable > 0 ? std::to_string(c.failure_factor()).substr(0, 5).c_str() : "-",
                    c.first_unstable > 0 ? (std::to_string(c.margin_of(0.2)).substr(0, 4) + "x").c_str() : "-");
        std::fflush(stdout);
      }
    }
  }
  const nlohmann::json j = {{"method", "factors <= 1 set directly; factors > 1 by dividing masses and inertias by f^2 "
                                       "at dt = t_c (exact time rescaling of a rate-independent scene)"},
                            {"steps", o.steps},
                            {"curves", curves}};
  const std::string path = (std::filesystem::path(o.out) / "stability.json").string();
  write_json_file(path, j);
  if (o.json)
    std::cout << j.dump() << "\n";
  else
    std::printf("written: %s\n", path.c_str());
  return 0;
}

}  // namespace

std::function<int()> add_converge_command(CLI::App& app) {
  auto o = std::make_shared<ConvergeOptions>();
  auto* cv = app.add_subcommand("converge", "speed against accuracy: convergence studies of the lab tests "
                                            "(docs/speed-accuracy.md)");
  cv->add_option("test", o->scene, join_names(lab::lab_test_names(), " | "))->check(CLI::IsMember(lab::lab_test_names()));
  cv->add_option("--knob", o->knob, join_names(converge::knob_names(), " | "));
  cv->add_option("--values", o->values,
                 "knob values: loading_speed in m/s; resolution as particles across the smaller side (>= 1) or "
                 "d_mean in m (< 1)")
      ->delimiter(',');
  cv->add_option("--seeds", o->seeds, "packing seeds")->delimiter(',');
  cv->add_option("--reference", o->reference,
                 "the knob value to measure errors against (default: highest fidelity; loading_speed 0: the zero-rate "
                 "limit, the default with two fixed speeds or more)");
  cv->add_option("--loading", o->loadings,
                 "loading_speed studies: lab.loading controls to run at every speed, each a series measured against "
                 "the same fixed-rate reference (" + join_names(lab::lab_settings_schema().field("loading", "--loading").choice_names()) + "; default: the base's)")
      ->delimiter(',');
  cv->add_option("--set", o->sets,
                 "NAME=VALUE on the base, as in dem lab: a micro-parameter (kn=2e8), lab.X (lab.loading_speed=0.05), "
                 "spec.X or <test>.X (ucs.d_mean=5e-4) (repeatable)");
  cv->add_flag("--no-chart", o->no_chart, "do not redraw the charts");

  auto common = [o](CLI::App* a) {
    a->add_option("--db", o->db, "results database")->capture_default_str();
    a->add_option("--out", o->out, "output folder for charts and JSON")->capture_default_str();
    a->add_option("--cache", o->cache, "sample cache folder ('' for none)")->capture_default_str();
    a->add_option("--tolerance", o->tolerance, "relative error tolerance")->capture_default_str();
    a->add_flag("--json", o->json, "print one JSON object");
  };
  auto outcomes = [o](CLI::App* a) {
    a->add_option("--outcomes", o->outcomes,
                  "outcomes to measure the error of, in place of the test's convergence outcomes (any the test "
                  "reports, e.g. failures_total)")
        ->delimiter(',');
  };
  common(cv);
  outcomes(cv);

  auto* choose = cv->add_subcommand("choose", "cheapest settings within the tolerance, from the database; writes "
                                              "<out>/chosen-<test>.json");
  choose->add_option("test", o->scene, join_names(lab::lab_test_names(), " | "))->required()->check(CLI::IsMember(lab::lab_test_names()));
  choose->add_option("--reference", o->references, "knob=value: reference of a knob (repeatable)");
  choose->add_option("--keep", o->keep,
                     "an earlier chosen-<test>.json: the knobs without data in the database keep its choice");
  choose->add_option("--max-dt-factor", o->max_dt_factor, "largest time-step factor to choose (stability cap)")
      ->capture_default_str();
  common(choose);
  outcomes(choose);

  auto* chart = cv->add_subcommand("chart", "redraw the convergence charts of a test from the database");
  chart->add_option("test", o->scene, join_names(lab::lab_test_names(), " | "))->required()->check(CLI::IsMember(lab::lab_test_names()));
  chart->add_option("--reference", o->references, "knob=value: reference of a knob (repeatable)");
  chart->add_option("--png", o->png, "path stem of the PNGs (default <out>/convergence-<test>)");
  common(chart);
  outcomes(chart);

  auto* inertial = cv->add_subcommand("inertial", "loading-rate error of every scene against the inertial number "
                                                    "(chart <out>/convergence-inertial.png)");
  inertial->add_option("--threshold", o->threshold, "quasi-static warning threshold to draw")->capture_default_str();
  inertial->add_option("--png", o->png, "path stem of the PNG");
  common(inertial);

  auto* stab = cv->add_subcommand("stability", "time-step factor at which the explicit integration fails, on small "
                                                "scenes; writes <out>/stability.json");
  stab->add_option("--steps", o->steps, "steps per probe")->capture_default_str();
  stab->add_option("--local-dampings", o->dampings, "local damping values")->delimiter(',');
  stab->add_flag("--large", o->large, "also the lab's UCS specimen (1270 particles, slower)");
  stab->add_option("--only", o->only, "scene names to probe")->delimiter(',');
  common(stab);

  return [o, cv, choose, chart, inertial, stab]() {
    if (!*cv) return -1;
    if (*choose) return run_choose(*o);
    if (*chart) return run_chart(*o);
    if (*inertial) return run_inertial(*o);
    if (*stab) return run_stability(*o);
    return run_study(*o);
  };
}

}  // namespace dem::cli
