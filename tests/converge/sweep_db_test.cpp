// A convergence study through the results database with a fake lab runner: runs recorded with
// their outcomes, resumed (complete runs skipped), failures recorded and retried, the
// quasi-static warning recorded, read back, summarised, chosen and charted.
#include <atomic>
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "converge/chart.hpp"
#include "converge/sweep.hpp"
#include "common/errors.hpp"
#include "common/stable_hash.hpp"
#include "store/sqlite_handle.hpp"
#include "support/temp_dir.hpp"

using namespace dem::converge;
namespace fs = std::filesystem;

namespace {

using dem::testing::TempDir;

// Tensile strength that grows with the loading speed, plus a little per seed; cost ~ 1/speed.
struct FakeRunner {
  int calls = 0;
  double peak_scale = 1.0;
  dem::lab::LabResult operator()(const RunConfig& c) {
    ++calls;
    dem::lab::LabResult o;
    const double t = 1e6 * (1.0 + c.spec.settings.loading_speed) + 1e3 * static_cast<double>(c.seed);
    o.outcomes = {{"tensile", t}, {"peak_stress", t * peak_scale}};
    o.particles = 100;
    o.steps = static_cast<std::int64_t>(1000 / c.spec.settings.loading_speed);
    o.wall_s = 0.01 / c.spec.settings.loading_speed;
    o.series.push_back({"stress_strain", {0.0, 0.01}, {0.0, t}});
    return o;
  }
};

SweepRequest brazilian_rates(std::vector<double> values) {
  SweepRequest r;
  r.base = default_base("brazilian");
  r.knob = Knob::loading_speed;
  r.values = std::move(values);
  r.seeds = {1, 2};
  r.inertial_threshold = 1e-2;  // the fake strengths are quasi-static at these rates
  return r;
}

std::int64_t count(const dem::store::ResultsDb& db, const std::string& sql) {
  return db.query(sql).rows.at(0).at(0).get<std::int64_t>();
}

}  // namespace

TEST_CASE("a convergence sweep is recorded, resumed, extended and read back") {
  TempDir dir;
  dem::store::ResultsDb db(dir.file("conv.sqlite"));
  FakeRunner fake;
  auto runner = [&fake](const RunConfig& c) { return fake(c); };

  std::ostringstream log;
  const SweepReport first = run_sweep(db, brazilian_rates({0.1, 0.2, 0.4}), runner, &log, "test-version");
  CHECK(first.ran == 6);
  CHECK(fake.calls == 6);
  CHECK(first.warnings.empty());
  CHECK(count(db, "SELECT COUNT(*) FROM campaigns WHERE kind = 'convergence' AND name = 'converge brazilian "
                  "loading_speed'") == 1);
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE state = 'complete' AND scene = 'brazilian'") == 6);
  CHECK(count(db, "SELECT COUNT(*) FROM series WHERE name = 'stress_strain'") == 12);
  CHECK_THAT(log.str(), Catch::Contains("loading_speed = 0.4 seed 2"));

  // Resumed: nothing runs again.
  const SweepReport again = run_sweep(db, brazilian_rates({0.1, 0.2, 0.4}), runner, nullptr, "test-version");
  CHECK(again.ran == 0);
  CHECK(again.skipped == 6);
  CHECK(fake.calls == 6);
  CHECK(again.campaign_id == first.campaign_id);

  // Extended: one more value, same campaign; a new code version would be new runs.
  const SweepReport more = run_sweep(db, brazilian_rates({0.05, 0.1}), runner, nullptr, "test-version");
  CHECK(more.ran == 2);
  CHECK(more.skipped == 2);
  CHECK(more.campaign_id == first.campaign_id);

  const std::vector<RunRecord> runs = load_runs(db, "brazilian");
  REQUIRE(runs.size() == 8);
  for (const RunRecord& r : runs) {
    CHECK(r.knob == Knob::loading_speed);
    CHECK(r.outcomes.at("tensile") == Approx(1e6 * (1 + r.value) + 1e3 * static_cast<double>(r.seed)));
    CHECK(r.particle_steps == Approx(100.0 * std::floor(1000 / r.value)));
    CHECK(r.wall_s == Approx(0.01 / r.value));
    CHECK(r.outcomes.at("strain_rate") == Approx(r.value / 0.025));
    // I computed here, independently of the library: rate * d * sqrt(rho / peak).
    const double I = r.value / 0.025 * 1e-3 * std::sqrt(2700.0 / r.outcomes.at("tensile"));
    CHECK(r.outcomes.at("inertial_number") == Approx(I));
    CHECK(r.outcomes.at("quasi_static") == 1.0);
  }
  CHECK(load_runs(db, "ucs").empty());
  CHECK(load_runs(db, "brazilian", Knob::dt_factor).empty());

  // Against the slowest rate (the zero-rate limit is the default; its own test is below).
  const std::vector<KnobSummary> all = summarize_test(db, "brazilian", {{Knob::loading_speed, 0.05}});
  REQUIRE(all.size() == 1);
  const KnobSummary& s = all[0];
  CHECK(s.reference_value == 0.05);
  REQUIRE(s.settings.size() == 4);
  CHECK(s.settings[3].value == 0.4);
  CHECK(s.settings[3].error == Approx(0.35e6 / (1.05e6 + 1.5e3)));

  // choose from the database: errors 4.8%, 14%, 33% -> nothing cheaper within 2%; 5% -> 0.1.
  const ChosenSettings c2 = choose_settings("brazilian", latest_per_knob(all), 0.02, 0.025);
  CHECK(c2.loading_speed == 0.05);
  const ChosenSettings c5 = choose_settings("brazilian", latest_per_knob(all), 0.05, 0.025);
  CHECK(c5.loading_speed == 0.1);
  CHECK(c5.choices.at(0).cost_ratio == Approx(2.0));
  CHECK(c5.strain_rate == Approx(0.1 / 0.025));
  CHECK(c5.inertial_number > 0);

  // Charts: both PNGs written.
  const auto paths = write_convergence_charts(all, 0.02, "test", dir.file("charts/conv"));
  REQUIRE(paths.size() == 2);
  for (const auto& p : paths) CHECK(fs::file_size(p) > 1000);
}

TEST_CASE("a loading_speed study runs each loading control as a series of one campaign") {
  TempDir dir;
  dem::store::ResultsDb db(dir.file("conv.sqlite"));
  FakeRunner fake;
  std::vector<std::string> loadings_run;
  auto runner = [&](const RunConfig& c) {
    loadings_run.push_back(dem::lab::lab_settings_schema().text(c.spec.settings, "loading"));
    return fake(c);
  };
  const SweepReport plain = run_sweep(db, brazilian_rates({0.1, 0.2}), runner, nullptr, "test-version");
  CHECK(plain.ran == 4);
  // The same fixed runs with a second control: the fixed ones keep their keys and are skipped.
  SweepRequest both = brazilian_rates({0.1, 0.2});
  both.loadings = {"fixed", "elastic_fast"};
  std::ostringstream log;
  const SweepReport second = run_sweep(db, both, runner, &log, "test-version");
  CHECK(second.skipped == 4);
  CHECK(second.ran == 4);
  CHECK(second.campaign_id == plain.campaign_id);
  CHECK(std::count(loadings_run.begin(), loadings_run.end(), "elastic_fast") == 4);
  CHECK_THAT(log.str(), Catch::Contains("loading_speed = 0.2 elastic_fast seed 2"));
  const std::vector<RunRecord> runs = load_runs(db, "brazilian");
  REQUIRE(runs.size() == 8);
  CHECK(std::count_if(runs.begin(), runs.end(), [](const RunRecord& r) { return r.loading == "elastic_fast"; }) == 4);
  const KnobSummary s = summarize_test(db, "brazilian").at(0);
  CHECK(s.reference().extrapolated);  // two fixed speeds: the zero-rate limit
  // tensile = 1e6 (1 + v) + 1e3 seed: the limit of each seed is 1e6 + 1e3 seed.
  CHECK(s.reference().mean.at("tensile") == Approx(1e6 + 1.5e3));
  CHECK(std::count_if(s.settings.begin(), s.settings.end(), [](const Setting& st) { return st.loading == "elastic_fast"; }) == 2);
  // The chart draws each control as its own series.
  const dem::plot::Chart chart = error_vs_cost_chart({s}, 0.02, "t");
  CHECK(std::count_if(chart.series.begin(), chart.series.end(),
                      [](const dem::plot::Series& x) { return x.label.find("[elastic_fast loading]") != std::string::npos; }) == 1);
  // An unknown control is refused before anything runs, naming the flag and the allowed names.
  SweepRequest bad = brazilian_rates({0.1});
  bad.loadings = {"slowly"};
  CHECK_THROWS_WITH(run_sweep(db, bad, runner, nullptr, "test-version"),
                    Catch::Contains("--loading") && Catch::Contains("elastic_fast"));
}

TEST_CASE("a failing run is recorded as failed with its error and retried by the next sweep") {
  TempDir dir;
  dem::store::ResultsDb db(dir.file("conv.sqlite"));
  int calls = 0;
  FakeRunner fake;
  auto flaky = [&](const RunConfig& c) {
    ++calls;
    if (c.value == 0.2 && calls < 10) throw dem::SimulationError("energy jumped: the integration is unstable");
    return fake(c);
  };
  SweepRequest r = brazilian_rates({0.1, 0.2});
  r.seeds = {1};
  const SweepReport rep = run_sweep(db, r, flaky, nullptr, "v");
  CHECK(rep.ran == 1);
  CHECK(rep.failed == 1);
  REQUIRE(rep.warnings.size() == 1);
  CHECK_THAT(rep.warnings[0], Catch::Contains("unstable"));
  CHECK(db.query("SELECT error FROM runs WHERE state = 'failed'").rows.at(0).at(0).get<std::string>() ==
        "energy jumped: the integration is unstable");
  CHECK(load_runs(db, "brazilian").size() == 1);  // failed runs are not data
  calls = 100;
  const SweepReport retry = run_sweep(db, r, flaky, nullptr, "v");
  CHECK(retry.ran == 1);
  CHECK(retry.skipped == 1);
  CHECK(count(db, "SELECT attempt FROM runs WHERE params_json LIKE '%\"value\":0.2%'") == 2);
}

TEST_CASE("a too fast loading rate is warned about and recorded as not quasi-static") {
  TempDir dir;
  dem::store::ResultsDb db(dir.file("conv.sqlite"));
  FakeRunner fake;
  fake.peak_scale = 1e-4;  // peak ~100 Pa (0.001 m/s) and ~900 Pa (8 m/s)
  auto runner = [&fake](const RunConfig& c) { return fake(c); };
  // Default threshold 1e-4. I = 0.004/s * 1 mm * sqrt(2700/100) = 2e-5 (quiet);
  // 320/s * 1 mm * sqrt(2700/900) = 0.55 (warned).
  SweepRequest r = brazilian_rates({0.0001, 8.0});
  r.inertial_threshold = 0;
  r.seeds = {1};
  std::ostringstream log;
  const SweepReport rep = run_sweep(db, r, runner, &log, "v");
  REQUIRE(rep.warnings.size() == 1);
  CHECK_THAT(rep.warnings[0], Catch::Contains("loading_speed = 8 seed 1"));
  CHECK_THAT(rep.warnings[0], Catch::Contains("too fast to be quasi-static"));
  CHECK_THAT(log.str(), Catch::Contains("warning: loading too fast"));
  const auto runs = load_runs(db, "brazilian");
  REQUIRE(runs.size() == 2);
  for (const auto& run : runs) CHECK(run.outcomes.at("quasi_static") == (run.value > 1 ? 0.0 : 1.0));
}

TEST_CASE("knob values are validated before anything runs") {
  const BaseSpec ucs = default_base("ucs");
  CHECK_THROWS_WITH(apply_knob(ucs, Knob::dt_factor, 1.5, 1), Catch::Contains("dt_factor = 1.5"));
  CHECK_THROWS_AS(apply_knob(ucs, Knob::local_damping, 1.0, 1), dem::InputError);
  CHECK_THROWS_AS(apply_knob(ucs, Knob::loading_speed, -0.1, 1), dem::InputError);
  CHECK(apply_knob(ucs, Knob::resolution, 25, 1).spec.d_mean() == Approx(1e-3));      // 25 across 2.5 cm
  CHECK(apply_knob(ucs, Knob::resolution, 0.0007, 1).spec.d_mean() == Approx(7e-4));  // a diameter
  CHECK_THROWS_AS(apply_knob(ucs, Knob::resolution, 2, 1), dem::InputError);       // 2 across: too coarse

  TempDir dir;
  dem::store::ResultsDb db(dir.file("conv.sqlite"));
  int calls = 0;
  SweepRequest r;
  r.base = ucs;
  r.knob = Knob::dt_factor;
  r.values = {0.2, 2.0};
  CHECK_THROWS_AS(run_sweep(db, r, [&](const RunConfig&) { ++calls; return dem::lab::LabResult{}; }, nullptr, "v"), dem::InputError);
  CHECK(calls == 0);
}

TEST_CASE("run keys differ by every field of the configuration and by code version") {
  const BaseSpec b = default_base("ucs");
  const RunConfig a = apply_knob(b, Knob::loading_speed, 0.1, 1);
  CHECK(run_key(a, "v") == run_key(apply_knob(b, Knob::loading_speed, 0.1, 1), "v"));
  CHECK(run_key(a, "v") != run_key(apply_knob(b, Knob::loading_speed, 0.1, 2), "v"));
  CHECK(run_key(a, "v") != run_key(apply_knob(b, Knob::loading_speed, 0.2, 1), "v"));
  CHECK(run_key(a, "v") != run_key(a, "w"));
  BaseSpec other = b;
  other.params.contact.bond.tensile_strength *= 1.1;
  CHECK(run_key(a, "v") != run_key(apply_knob(other, Knob::loading_speed, 0.1, 1), "v"));
  BaseSpec cached = b;
  cached.cache_dir = "/elsewhere";
  CHECK(run_key(a, "v") == run_key(apply_knob(cached, Knob::loading_speed, 0.1, 1), "v"));
}

TEST_CASE("a stopped convergence sweep claims no further run and the next one finishes it") {
  TempDir dir;
  dem::store::ResultsDb db(dir.file("conv.sqlite"));
  FakeRunner fake;
  std::atomic<bool> stop{false};
  // The signal arrives during the second run: it finishes and is recorded, no third is claimed.
  auto runner = [&](const RunConfig& c) {
    if (fake.calls == 1) stop = true;
    return fake(c);
  };
  const SweepReport first = run_sweep(db, brazilian_rates({0.1, 0.2, 0.4}), runner, nullptr, "test-version", &stop);
  CHECK(first.ran == 2);
  CHECK(first.stopped == 4);
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE state = 'complete'") == 2);
  stop = false;
  const SweepReport rest = run_sweep(db, brazilian_rates({0.1, 0.2, 0.4}), runner, nullptr, "test-version", &stop);
  CHECK(rest.ran == 4);
  CHECK(rest.skipped == 2);
  CHECK(rest.stopped == 0);
}

// A knob renamed to its lab setting's name: the old schema version stored the sweep under the
// old name, and opening the database migrates it.
struct KnobRename {
  const char* former;
  const char* now;
  Knob knob;
  std::vector<double> values;
  int version;  // the last schema version with the former name
};

TEST_CASE("an older database has a knob renamed to its lab setting's name, with run keys a sweep finds") {
  const KnobRename rename = GENERATE(KnobRename{"damping", "local_damping", Knob::local_damping, {0.5, 0.7}, 2},
                                     KnobRename{"loading_rate", "loading_speed", Knob::loading_speed, {0.1, 0.2}, 3});
  const std::string former = rename.former, now = rename.now;
  CAPTURE(former);
  TempDir dir;
  const std::string path = dir.file("old.sqlite");
  FakeRunner fake;
  auto runner = [&fake](const RunConfig& c) { return fake(c); };
  SweepRequest request = brazilian_rates(rename.values);
  request.knob = rename.knob;
  std::int64_t campaign_id = 0;
  {
    dem::store::ResultsDb db(path);
    const SweepReport first = run_sweep(db, request, runner, nullptr, "test-version");
    REQUIRE(first.ran == 4);
    campaign_id = first.campaign_id;
  }
  // Rewritten as the old schema version stored such a sweep: the former knob name everywhere, and
  // the run key "convergence\n<test>\n<params>\n<code version>" hashed over those parameters.
  {
    using namespace dem::store::sqlite;
    Connection c(path, OpenMode::read_write_create);
    std::string spec;
    {
      Statement st = c.prepare("SELECT spec_json FROM campaigns WHERE campaign_id = ?1");
      st.bind(1, campaign_id);
      REQUIRE(st.step());
      nlohmann::json j = nlohmann::json::parse(st.column_text(0));
      j["knob"] = former;
      spec = j.dump();
    }
    Statement up = c.prepare("UPDATE campaigns SET name = ?3, spec_json = ?1, spec_hash = ?2");
    up.bind(1, spec).bind(2, dem::stable_hash(spec)).bind(3, "converge brazilian " + former).run();
    std::vector<std::pair<std::int64_t, std::string>> runs;
    {
      Statement st = c.prepare("SELECT run_id, params_json FROM runs");
      while (st.step()) runs.emplace_back(st.column_int64(0), st.column_text(1));
    }
    REQUIRE(runs.size() == 4);
    for (const auto& [id, text] : runs) {
      nlohmann::json p = nlohmann::json::parse(text);
      p["knob"] = former;
      Statement r = c.prepare("UPDATE runs SET params_json = ?1, run_key = ?2, "
                              "group_key = ?4 || substr(group_key, length(?5) + 1) WHERE run_id = ?3");
      r.bind(1, p.dump()).bind(2, dem::stable_hash("convergence\nbrazilian\n" + p.dump() + "\ntest-version")).bind(3, id);
      r.bind(4, former).bind(5, now).run();
    }
    Statement co = c.prepare("UPDATE run_coordinates SET name = ?1 WHERE name = ?2");
    co.bind(1, former).bind(2, now).run();
    Statement v = c.prepare("UPDATE schema_info SET value = ?1 WHERE key = 'schema_version'");
    v.bind(1, std::to_string(rename.version)).run();
  }
  dem::store::ResultsDb db(path);
  CHECK(db.schema_version() == dem::store::ResultsDb::kSchemaVersion);
  const auto n = [&db](const std::string& sql, const std::string& name) {
    return db.query(sql, {name}).rows.at(0).at(0).get<std::int64_t>();
  };
  CHECK(n("SELECT COUNT(*) FROM campaigns WHERE name = 'converge brazilian ' || ?1 AND "
          "json_extract(spec_json, '$.knob') = ?1", now) == 1);
  CHECK(n("SELECT COUNT(*) FROM runs WHERE json_extract(params_json, '$.knob') = ?1 AND "
          "substr(group_key, 1, length(?1) + 1) = ?1 || '='", now) == 4);
  CHECK(n("SELECT COUNT(*) FROM run_coordinates WHERE name = ?1", now) == 4);
  CHECK(n("SELECT COUNT(*) FROM run_coordinates WHERE name = ?1", former) == 0);
  // The same sweep finds every run complete under its recomputed key, in the same campaign.
  const SweepReport again = run_sweep(db, request, runner, nullptr, "test-version");
  CHECK(again.ran == 0);
  CHECK(again.skipped == 4);
  CHECK(again.campaign_id == campaign_id);
  CHECK(fake.calls == 4);
  CHECK(load_runs(db, "brazilian", rename.knob).size() == 4);
}
