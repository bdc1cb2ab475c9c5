// Full sweeps with the synthetic runner on a temporary database: everything recorded, resume
// skips complete runs and requeues stale ones, a failing run does not stop the others, the
// parallel sweep records what the serial one does, SIGINT leaves a resumable database, and the
// summary views and query commands give back the runner's numbers.
#include <catch2/catch.hpp>

#include <sstream>

#include "common/format.hpp"

#include <cmath>
#include <map>
#include <thread>

#include "common/stable_hash.hpp"
#include "store/sqlite_handle.hpp"
#include "study/campaign.hpp"
#include "study/queries.hpp"
#include "study/sweep.hpp"
#include "study_test_support.hpp"

using Catch::Contains;
using dem::store::ResultsDb;
using dem::study::RunOutcome;
using study_test::count;
using study_test::FakeShear;
using study_test::TempDir;

namespace {

dem::study::SweepPlan make_plan(const std::vector<std::string>& dims = {"alpha=0,5,10,20", "seed=1,2,3"},
                                const nlohmann::json& campaign = study_test::small_campaign_json()) {
  dem::study::SweepRequest r;
  r.dimensions = dem::study::parse_dimensions(dims);
  return dem::study::build_plan(dem::study::parse_campaign(campaign), r, "test");
}

std::int64_t open_campaign(ResultsDb& db, const dem::study::SweepPlan& plan) {
  return db.ensure_campaign("sweep", plan.campaign_name, plan.campaign_spec, "test");
}

dem::study::SweepOptions options(int cores = 1) {
  dem::study::SweepOptions o;
  o.cores = cores;
  o.policy.heartbeat_s = 0.05;
  o.policy.stale_after_s = 30;
  return o;
}

std::map<std::string, double> outcomes_of(const ResultsDb& db, const std::string& key) {
  const auto q = db.query(
      "SELECT o.name, o.value FROM outcomes o JOIN runs r ON r.run_id = o.run_id WHERE r.run_key = ?1", {key});
  std::map<std::string, double> out;
  for (const auto& row : q.rows) out[row[0].get<std::string>()] = row[1].is_null() ? NAN : row[1].get<double>();
  return out;
}

// Everything recorded about a run except timings and ids, as text to compare.
std::string record_of(const ResultsDb& db, const std::string& key) {
  auto o = outcomes_of(db, key);
  o.erase("wall_s");
  std::string text = nlohmann::json(o).dump();
  const nlohmann::json k = key;
  text += dem::store::format_csv(db.query(
      "SELECT s.name, s.idx, s.x, s.y FROM series s JOIN runs r ON r.run_id = s.run_id WHERE r.run_key = ?1 "
      "ORDER BY s.name, s.idx",
      {k}));
  text += dem::store::format_csv(db.query(
      "SELECT e.idx, e.step, e.time, e.displacement, e.x, e.y, e.particle_i, e.particle_j, e.type, e.f, e.fn, e.fs, e.m "
      "FROM events e JOIN runs r ON r.run_id = e.run_id WHERE r.run_key = ?1 ORDER BY e.idx",
      {k}));
  text += dem::store::format_csv(db.query(
      "SELECT state, attempt, alpha, seed, normal_stress, scale, particles, steps, params_json FROM runs WHERE run_key = ?1",
      {k}));
  return text;
}

double cst_ratio(const dem::lab::DirectShearResult& r) {
  return static_cast<double>(r.final_failures.cst) / static_cast<double>(r.final_failures.total());
}

}  // namespace

TEST_CASE("a sweep records every run complete with its outcomes, series and failure events", "[study][sweep]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  const auto plan = make_plan();
  FakeShear fake;
  const auto report = dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, fake.runner(), options());
  CHECK(report.exit_code() == 0);
  CHECK(report.count(RunOutcome::complete) == 12);
  CHECK(fake.calls() == 12);
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE state = 'complete'") == 12);

  for (const auto& run : plan.runs) {
    INFO(run.label());
    const auto r = fake.result(run.run_key);
    const auto o = outcomes_of(db, run.run_key);
    CHECK(o.at("crack_init_stress") == r.crack_init_stress);
    CHECK(o.at("peak_stress") == r.peak_stress);
    CHECK(o.at("peak_displacement") == r.peak_displacement);
    CHECK(o.at("residual_stress") == r.residual_stress);
    CHECK(o.at("failures_total") == r.final_failures.total());
    CHECK(o.at("failures_tensile") == r.final_failures.tensile);
    CHECK(o.at("failures_compressive") == r.final_failures.compressive);
    CHECK(o.at("failures_tst") == r.final_failures.tst);
    CHECK(o.at("failures_cst") == r.final_failures.cst);
    CHECK(o.at("cst_ratio") == Approx(cst_ratio(r)));
    CHECK(o.at("failures_tension_side") == r.final_failures.tensile + r.final_failures.tst);
    CHECK(o.at("failures_compression_side") == r.final_failures.compressive + r.final_failures.cst);
    CHECK(o.at("bridge_cst_axis_share") == r.bridges.cst_axis_share);
    CHECK(o.at("particles") == r.particles);
    CHECK(o.at("steps") == r.steps);
    CHECK(o.at("wall_s") >= 0);
    CHECK(r.final_failures.total() > 100);

    const nlohmann::json key = run.run_key;
    const auto row = db.query("SELECT alpha, seed, normal_stress, scale, threads, particles, steps, attempt, "
                              "params_json FROM runs WHERE run_key = ?1",
                              {key})
                         .rows.at(0);
    CHECK(row[0].get<double>() == run.alpha_percent);
    CHECK(row[1].get<std::int64_t>() == static_cast<std::int64_t>(run.seed));
    CHECK(row[2].get<double>() == 0.1e6);
    CHECK(row[3] == "quick");
    CHECK(row[4] == 1);
    CHECK(row[5].get<std::int64_t>() == r.particles);
    CHECK(row[7] == 1);
    CHECK(nlohmann::json::parse(row[8].get<std::string>()) == run.params);

    const auto stress = db.query("SELECT s.x, s.y FROM series s JOIN runs r ON r.run_id = s.run_id "
                                 "WHERE r.run_key = ?1 AND s.name = 'shear_stress' ORDER BY s.idx",
                                 {key});
    REQUIRE(stress.rows.size() == r.curve.size());
    for (std::size_t i = 0; i < r.curve.size(); ++i) {
      CHECK(stress.rows[i][0].get<double>() == r.curve[i].displacement);
      CHECK(stress.rows[i][1].get<double>() == r.curve[i].shear_stress);
    }
    CHECK(count(db, "SELECT COUNT(DISTINCT s.name) FROM series s JOIN runs r ON r.run_id = s.run_id WHERE r.run_key = ?1",
                {key}) == 8);
    const auto cst_end = db.query("SELECT s.y FROM series s JOIN runs r ON r.run_id = s.run_id WHERE r.run_key = ?1 "
                                  "AND s.name = 'failures_cst' ORDER BY s.idx DESC LIMIT 1",
                                  {key});
    CHECK(cst_end.rows.at(0).at(0).get<double>() == r.final_failures.cst);

    CHECK(count(db, "SELECT COUNT(*) FROM events e JOIN runs r ON r.run_id = e.run_id WHERE r.run_key = ?1", {key}) ==
          static_cast<std::int64_t>(r.failures.size()));
    CHECK(count(db, "SELECT COUNT(*) FROM events e JOIN runs r ON r.run_id = e.run_id WHERE r.run_key = ?1 AND "
                    "e.type = 'CST'",
                {key}) == r.final_failures.cst);
    CHECK(count(db, "SELECT COUNT(*) FROM events e JOIN runs r ON r.run_id = e.run_id WHERE r.run_key = ?1 AND "
                    "e.type = 'TST'",
                {key}) == r.final_failures.tst);
    const auto first = db.query("SELECT e.x, e.y, e.displacement, e.particle_i FROM events e JOIN runs r ON "
                                "r.run_id = e.run_id WHERE r.run_key = ?1 AND e.idx = 0",
                                {key})
                           .rows.at(0);
    CHECK(first[0].get<double>() == r.failures[0].x);
    CHECK(first[1].get<double>() == r.failures[0].y);
    CHECK(first[2].get<double>() == r.failure_displacement[0]);
    CHECK(first[3].get<std::int64_t>() == r.failures[0].id_i);
  }
}

TEST_CASE("the same sweep again skips every complete run without calling the runner", "[study][sweep][resume]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  const auto plan = make_plan();
  FakeShear first;
  REQUIRE(dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, first.runner(), options()).exit_code() == 0);
  FakeShear second;
  const auto again = dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, second.runner(), options(2));
  CHECK(second.calls() == 0);
  CHECK(again.count(RunOutcome::already_complete) == 12);
  CHECK(again.exit_code() == 0);
  CHECK(count(db, "SELECT COUNT(*) FROM runs") == 12);
  CHECK(count(db, "SELECT MAX(attempt) FROM runs") == 1);
  // A wider sweep runs only the new runs, in the same campaign.
  const auto wider = make_plan({"alpha=0,5,10,20,30", "seed=1,2,3"});
  FakeShear third;
  const auto more = dem::study::run_sweep(db, open_campaign(db, wider), wider.runs, third.runner(), options(2));
  CHECK(third.calls() == 3);
  CHECK(more.count(RunOutcome::complete) == 3);
  CHECK(count(db, "SELECT COUNT(DISTINCT campaign_id) FROM runs") == 1);
}

TEST_CASE("a run that throws is recorded failed with its error; the others complete and a rerun retries it",
          "[study][sweep]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  const auto plan = make_plan();
  FakeShear fake;
  const std::string bad = plan.runs[4].run_key;
  fake.fail_keys = {bad};
  const auto report = dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, fake.runner(), options(2));
  CHECK(report.exit_code() == 1);
  CHECK(report.count(RunOutcome::failed) == 1);
  CHECK(report.count(RunOutcome::complete) == 11);
  CHECK(report.runs[4].outcome == RunOutcome::failed);
  CHECK_THAT(report.runs[4].error, Contains("synthetic failure"));
  CHECK(db.run_state(bad) == "failed");
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE state = 'complete'") == 11);
  const nlohmann::json key = bad;
  CHECK_THAT(db.query("SELECT error FROM runs WHERE run_key = ?1", {key}).rows.at(0).at(0).get<std::string>(),
             Contains("synthetic failure of run " + bad));
  CHECK(count(db, "SELECT COUNT(*) FROM outcomes o JOIN runs r ON r.run_id = o.run_id WHERE r.run_key = ?1", {key}) == 0);

  FakeShear retry;
  const auto again = dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, retry.runner(), options());
  CHECK(retry.calls() == 1);
  CHECK(again.exit_code() == 0);
  CHECK(db.run_state(bad) == "complete");
  CHECK(count(db, "SELECT attempt FROM runs WHERE run_key = ?1", {key}) == 2);
}

TEST_CASE("a running run with a stale heartbeat is requeued; one with a fresh heartbeat is left to its worker",
          "[study][sweep][resume]") {
  TempDir dir;
  const std::string path = dir.file("dem.sqlite");
  ResultsDb db(path);
  const auto plan = make_plan();
  const auto campaign = open_campaign(db, plan);
  // Two runs claimed by "another process": one died an hour ago, one is alive.
  const auto stale = db.claim_run(dem::study::run_request(plan.runs[2], campaign), 30);
  const auto live = db.claim_run(dem::study::run_request(plan.runs[7], campaign), 30);
  {
    dem::store::sqlite::Connection raw(path, dem::store::sqlite::OpenMode::read_write_create);
    raw.set_busy_timeout_ms(10'000);
    raw.exec("UPDATE runs SET heartbeat_at = heartbeat_at - 3600 WHERE run_id = " + std::to_string(stale.run_id));
  }
  FakeShear fake;
  const auto report = dem::study::run_sweep(db, campaign, plan.runs, fake.runner(), options());
  CHECK(fake.calls() == 11);
  CHECK(report.runs[2].outcome == RunOutcome::complete);
  CHECK(report.runs[2].attempt == 2);
  CHECK(report.runs[7].outcome == RunOutcome::busy);
  CHECK(report.exit_code() == 0);
  CHECK(db.run_state(plan.runs[2].run_key) == "complete");
  CHECK(db.run_state(plan.runs[7].run_key) == "running");
  CHECK(live.run_id == report.runs[7].run_id);
}

TEST_CASE("a parallel sweep records exactly what a serial one does", "[study][sweep][determinism]") {
  TempDir dir;
  const auto plan = make_plan();
  ResultsDb serial(dir.file("serial.sqlite")), parallel(dir.file("parallel.sqlite"));
  FakeShear one, many;
  const auto s = dem::study::run_sweep(serial, open_campaign(serial, plan), plan.runs, one.runner(), options(1));
  auto o = options();
  o.jobs = 4;
  const auto p = dem::study::run_sweep(parallel, open_campaign(parallel, plan), plan.runs, many.runner(), o);
  CHECK(s.workers.workers == 1);
  CHECK(p.workers.workers == 4);
  CHECK(p.workers.threads_per_run == 1);
  for (int t : many.threads_seen()) CHECK(t == 1);
  for (const auto& run : plan.runs) {
    INFO(run.label());
    const std::string a = record_of(serial, run.run_key), b = record_of(parallel, run.run_key);
    CHECK(a.size() > 1000);
    CHECK(a == b);
  }
}

TEST_CASE("with fewer runs than cores each run gets the cores divided among the runs", "[study][sweep]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  const auto plan = make_plan({"alpha=0", "seed=1,2"});
  FakeShear fake;
  const auto report = dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, fake.runner(), options(8));
  CHECK(report.workers.workers == 2);
  CHECK(report.workers.threads_per_run == 4);
  CHECK(fake.threads_seen() == std::vector<int>{4, 4});
  CHECK(count(db, "SELECT SUM(threads) FROM runs") == 8);
}

TEST_CASE("the summary views give back the runner's outcomes, and mean and sd over seeds", "[study][sweep][summary]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  const auto plan = make_plan();
  FakeShear fake;
  REQUIRE(dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, fake.runner(), options()).exit_code() == 0);

  const auto runs = db.query(
      "SELECT r.run_key, s.alpha, s.seed, s.crack_init_stress, s.peak_stress, s.residual_stress, s.failures_total, "
      "s.failures_cst, s.failures_tst, s.cst_ratio FROM run_summary s JOIN runs r ON r.run_id = s.run_id");
  REQUIRE(runs.rows.size() == 12);
  std::map<double, std::vector<dem::lab::DirectShearResult>> by_alpha;
  for (const auto& row : runs.rows) {
    const auto r = fake.result(row[0].get<std::string>());
    CHECK(row[3].get<double>() == r.crack_init_stress);
    CHECK(row[4].get<double>() == r.peak_stress);
    CHECK(row[5].get<double>() == r.residual_stress);
    CHECK(row[6].get<double>() == r.final_failures.total());
    CHECK(row[7].get<double>() == r.final_failures.cst);
    CHECK(row[8].get<double>() == r.final_failures.tst);
    CHECK(row[9].get<double>() == Approx(cst_ratio(r)));
    by_alpha[row[1].get<double>()].push_back(r);
  }
  const auto alpha = db.query("SELECT alpha, runs, peak_stress_mean, peak_stress_sd, crack_init_stress_mean, "
                              "cst_ratio_mean FROM group_summary ORDER BY alpha");
  REQUIRE(alpha.rows.size() == 4);
  double previous_peak = INFINITY;
  for (const auto& row : alpha.rows) {
    const auto& rs = by_alpha.at(row[0].get<double>());
    REQUIRE(rs.size() == 3);
    CHECK(row[1] == 3);
    const double mean = (rs[0].peak_stress + rs[1].peak_stress + rs[2].peak_stress) / 3;
    double ss = 0;
    for (const auto& r : rs) ss += (r.peak_stress - mean) * (r.peak_stress - mean);
    CHECK(row[2].get<double>() == Approx(mean).epsilon(1e-12));
    CHECK(row[3].get<double>() == Approx(std::sqrt(ss / 2)).epsilon(1e-9));
    CHECK(row[4].get<double>() ==
          Approx((rs[0].crack_init_stress + rs[1].crack_init_stress + rs[2].crack_init_stress) / 3).epsilon(1e-12));
    CHECK(row[5].get<double>() == Approx((cst_ratio(rs[0]) + cst_ratio(rs[1]) + cst_ratio(rs[2])) / 3).epsilon(1e-12));
    CHECK(row[2].get<double>() < previous_peak);  // the fake's peak falls with alpha, as the paper's Fig. 5
    previous_peak = row[2].get<double>();
  }

  // The same numbers through `study summary`.
  const std::string csv = dem::study::summary(db, std::string("test-alpha"), dem::study::Format::csv,
                                              dem::study::SummaryTable::runs);
  CHECK_THAT(csv, Contains("run_id,campaign,parameter_set,group_key,seed,crack_init_stress,peak_stress,"
                           "residual_stress,failures_total,failures_tension_side,failures_compression_side,"
                           "compression_side_ratio\n"));
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 13);
  const auto both = nlohmann::json::parse(dem::study::summary(db, std::nullopt, dem::study::Format::json));
  CHECK(both.at("run_summary").size() == 12);
  CHECK(both.at("group_summary").size() == 4);
  CHECK(both.at("group_summary").at(3).at("peak_stress_mean").get<double>() == Approx(previous_peak));
}

TEST_CASE("SIGINT: no further run is claimed, the running one is recorded interrupted, the rerun resumes",
          "[study][sweep][resume]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  const auto plan = make_plan();
  std::atomic<bool> stop{false};
  FakeShear fake;
  fake.on_point = [&](const dem::study::RunPlan& r, const dem::lab::ShearPoint& p) {
    if (r.index == 1 && p.displacement > 1e-3) stop = true;  // Ctrl-C during the second run
  };
  auto o = options();
  o.stop = &stop;
  const auto report = dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, fake.runner(), o);
  CHECK(report.interrupted);
  CHECK(report.exit_code() == 130);
  CHECK(report.count(RunOutcome::complete) == 1);
  CHECK(report.count(RunOutcome::interrupted) == 1);
  CHECK(report.count(RunOutcome::not_started) == 10);
  CHECK(fake.calls() == 2);
  // The runs not started are left queued: `study list` shows what remains.
  CHECK(count(db, "SELECT COUNT(*) FROM runs") == 12);
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE state = 'queued'") == 10);
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE state = 'complete'") == 1);
  CHECK(db.run_state(plan.runs[1].run_key) == "interrupted");  // a state of its own, not a failure
  const nlohmann::json key = plan.runs[1].run_key;
  CHECK_THAT(db.query("SELECT error FROM runs WHERE run_key = ?1", {key}).rows.at(0).at(0).get<std::string>(),
             Contains("interrupted"));
  CHECK(count(db, "SELECT COUNT(*) FROM series s JOIN runs r ON r.run_id = s.run_id WHERE r.run_key = ?1", {key}) == 0);

  FakeShear resume;
  const auto again = dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, resume.runner(), options(2));
  CHECK(resume.calls() == 11);
  CHECK(again.exit_code() == 0);
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE state = 'complete'") == 12);
}

TEST_CASE("a running run's heartbeat is refreshed while it runs", "[study][sweep]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  const auto plan = make_plan({"alpha=0", "seed=1"});
  FakeShear fake;
  double started = 0, beat = 0;
  std::string state;
  fake.on_point = [&](const dem::study::RunPlan& r, const dem::lab::ShearPoint&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const auto row =
        db.query("SELECT started_at, heartbeat_at, state FROM runs WHERE run_key = ?1", {r.run_key}).rows.at(0);
    started = row[0].get<double>();
    beat = row[1].get<double>();
    state = row[2].get<std::string>();
  };
  auto o = options();
  o.policy.heartbeat_s = 0.02;
  REQUIRE(dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, fake.runner(), o).exit_code() == 0);
  CHECK(state == "running");
  CHECK(beat - started > 0.1);  // 60 points x 5 ms, heartbeats every 20 ms
}

TEST_CASE("the study command line sweeps, lists, shows, summarises, queries and exports", "[study][sweep][cli]") {
  TempDir dir;
  const std::string db = dir.file("results/dem.sqlite");
  const std::string campaign = study_test::write_campaign(dir);
  FakeShear fake;
  auto sweep = study_test::cli({"sweep", "alpha=0,10", "seed=1,2", "--campaign", campaign, "--db", db, "--json",
                                "--heartbeat", "0.05", "--fields"},
                               fake.backend());
  REQUIRE(sweep.code == 0);
  const auto report = nlohmann::json::parse(sweep.out);
  CHECK(report.at("counts").at("complete") == 4);
  CHECK(report.at("campaign") == "test-alpha");
  CHECK_THAT(sweep.err, Contains("[4/4]") && Contains("complete alpha=10% seed=2") && Contains("ETA"));
  // Field pictures go next to the database, one directory per run, and are recorded as artifacts.
  const std::string key = report.at("runs").at(0).at("run_key");
  CHECK(std::filesystem::exists(dir.file("results/fields/test-alpha/" + key + "/bond_breakage.png")));

  const auto again =
      study_test::cli({"sweep", "alpha=0,10", "seed=1,2", "--campaign", campaign, "--db", db}, fake.backend());
  CHECK(again.code == 0);
  CHECK_THAT(again.out, Contains("0 complete, 4 already complete"));
  CHECK(fake.calls() == 4);

  const auto list = study_test::cli({"list", "--db", db, "--json"});
  REQUIRE(list.code == 0);
  const auto campaigns = nlohmann::json::parse(list.out);
  REQUIRE(campaigns.size() == 1);
  CHECK(campaigns[0].at("name") == "test-alpha");
  CHECK(campaigns[0].at("complete") == 4);
  CHECK(campaigns[0].at("failed") == 0);
  CHECK_THAT(study_test::cli({"list", "--db", db}).out, Contains("test-alpha"));

  const std::int64_t run_id = report.at("runs").at(3).at("run_id");
  const auto r = fake.result(report.at("runs").at(3).at("run_key"));
  const auto show = study_test::cli({"show", std::to_string(run_id), "--db", db, "--json"});
  REQUIRE(show.code == 0);
  const auto shown = nlohmann::json::parse(show.out);
  CHECK(shown.at("run").at("state") == "complete");
  CHECK(shown.at("outcomes").at("peak_stress").get<double>() == r.peak_stress);
  CHECK(shown.at("params").at("seed") == 2);
  CHECK(shown.at("series").at("shear_stress") == 60);
  CHECK(shown.at("events").at("CST") == r.final_failures.cst);
  CHECK(shown.at("artifacts").size() == 3);
  const auto text = study_test::cli({"show", std::to_string(run_id), "--db", db});
  CHECK_THAT(text.out, Contains("peak_stress") && Contains("shear_stress") && Contains("bond_breakage.png"));

  const auto summary = study_test::cli({"summary", "--campaign", "test-alpha", "--db", db});
  CHECK(summary.code == 0);
  CHECK_THAT(summary.out, Contains("run_summary") && Contains("group_summary") && Contains("peak_kPa (sd)") &&
                             Contains("stresses in kPa") && Contains("campaign test-alpha, parameter set "));
  // the run's peak in kPa, to 4 significant digits
  CHECK_THAT(summary.out, Contains(dem::format_number(r.peak_stress / 1e3, 4)));
  // The default fits 100 columns; --wide has every column of the views.
  std::size_t widest = 0;
  for (std::size_t at = 0, next; at < summary.out.size(); at = next + 1) {
    next = summary.out.find('\n', at);
    if (next == std::string::npos) next = summary.out.size();
    widest = std::max(widest, next - at);
  }
  CHECK(widest <= 100);
  const auto wide = study_test::cli({"summary", "--campaign", "test-alpha", "--wide", "--db", db});
  CHECK_THAT(wide.out, Contains("peak_sd_kPa") && Contains("tension_side") && Contains("parameter_set"));

  const auto q = study_test::cli({"query", "SELECT COUNT(*) AS n FROM run_summary WHERE alpha = 10", "--json", "--db", db});
  CHECK(q.code == 0);
  CHECK(nlohmann::json::parse(q.out) == nlohmann::json::parse(R"([{"n": 2}])"));

  const auto csv = study_test::cli({"export", std::to_string(run_id), "--series", "shear_stress", "--csv", "--db", db});
  REQUIRE(csv.code == 0);
  CHECK(csv.out.rfind("shear_displacement_m,shear_stress_pa\n", 0) == 0);  // units in the header
  CHECK(std::count(csv.out.begin(), csv.out.end(), '\n') == 61);
  const auto missing = study_test::cli({"export", std::to_string(run_id), "--series", "stress", "--db", db});
  CHECK(missing.code == 2);
  CHECK_THAT(missing.err, Contains("no series 'stress'") && Contains("failures_cst"));
  const auto events = study_test::cli({"export", std::to_string(run_id), "--events", "--db", db});
  CHECK(std::count(events.out.begin(), events.out.end(), '\n') == static_cast<long>(r.failures.size()) + 1);
  CHECK(events.out.rfind("idx,step,time_s,shear_displacement_m,x_m,y_m,particle_i,particle_j,type,stress_ratio,fn_n,fs_n,m_nm\n", 0) == 0);
}

TEST_CASE("study summary of a test other than the direct shear: its key outcomes per run and per group, in "
          "display units, and long form in CSV and JSON", "[study][sweep][summary]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  const nlohmann::json campaign = nlohmann::json::parse(R"({
    "name": "ucs-sweep", "test": "ucs", "spec": {"width": 0.01, "height": 0.02, "d_mean": 0.001},
    "parameters": {}, "alpha": [0, 5], "seeds": [1, 2, 3]})");
  const auto plan = make_plan({}, campaign);
  REQUIRE(plan.runs.size() == 6);
  // E = 0.28 GPa + seed MPa, one ucs per alpha: the group mean of alpha = 0 is 0.282 GPa, sd 0.001 GPa.
  const dem::study::LabRunner runner = [](const dem::study::RunPlan& p, const dem::lab::RunContext&) {
    dem::lab::LabResult r;
    r.test = "ucs";
    r.outcomes = {{"E", 2.8e8 + 1e6 * static_cast<double>(p.seed)},
                  {"nu", 0.3},
                  {"ucs", p.alpha_percent > 0 ? 1.5e6 : 2.16e6},
                  {"failures_total", 100.0 * static_cast<double>(p.seed)}};
    return r;
  };
  REQUIRE(dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, runner, options()).exit_code() == 0);

  const std::string text = dem::study::summary(db, std::string("ucs-sweep"), dem::study::Format::text);
  CAPTURE(text);
  CHECK_THAT(text, Contains("runs of the ucs test") && Contains("ucs groups"));
  CHECK_THAT(text, Contains("E_GPa (sd)") && Contains("ucs_MPa (sd)") && Contains("nu (sd)"));
  CHECK_THAT(text, Contains("0.282 (0.001)") && Contains("2.16 (0)") && Contains("1.5 (0)") && Contains("200 (100)"));
  CHECK_THAT(text, !Contains("run_summary") && !Contains("peak_kPa"));  // no direct shear tables

  const auto j = nlohmann::json::parse(dem::study::summary(db, std::string("ucs-sweep"), dem::study::Format::json));
  // 2 groups x 8 outcomes: the runner's 4 and the record's wall_s, particles, bonds, steps
  REQUIRE(j.at("outcome_summary").size() == 16);
  REQUIRE(j.at("run_outcomes").size() == 48);  // 6 runs x 8 outcomes
  int checked = 0;
  for (const auto& row : j.at("outcome_summary"))
    if (row.at("outcome") == "E") {
      CHECK(row.at("mean").get<double>() == Approx(2.82e8));
      CHECK(row.at("sd").get<double>() == Approx(1e6));
      CHECK(row.at("runs").get<int>() == 3);
      ++checked;
    }
  CHECK(checked == 2);
  const std::string csv = dem::study::summary(db, std::string("ucs-sweep"), dem::study::Format::csv,
                                              dem::study::SummaryTable::groups);
  CHECK_THAT(csv, Contains("campaign,scene,parameter_set,group_key,outcome,runs,mean,sd\n"));
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 17);
}

TEST_CASE("a version-4 database's uniaxial runs become ucs runs: a study finds them under their new keys, a "
          "calibration run keeps its key, lab_summary lists both", "[study][sweep][migration]") {
  TempDir dir;
  const std::string path = dir.file("dem.sqlite");
  const nlohmann::json campaign = nlohmann::json::parse(R"({
    "name": "ucs-sweep", "test": "ucs", "spec": {"width": 0.01, "height": 0.02, "d_mean": 0.001},
    "parameters": {}, "alpha": [0], "seeds": [1, 2]})");
  const auto plan = make_plan({}, campaign);
  REQUIRE(plan.runs.size() == 2);
  int calls = 0;
  const dem::study::LabRunner runner = [&calls](const dem::study::RunPlan& p, const dem::lab::RunContext&) {
    ++calls;
    dem::lab::LabResult r;
    r.test = "ucs";
    r.outcomes = {{"E", 2.8e8 + 1e6 * static_cast<double>(p.seed)}, {"ucs", 2.16e6}};
    return r;
  };
  {
    ResultsDb db(path);
    REQUIRE(dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, runner, options()).exit_code() == 0);
    const auto cal = db.ensure_campaign("calibration", "cal", {{"targets", {1}}}, "test");
    dem::store::RunRequest rq;
    rq.campaign_id = cal;
    rq.run_key = "calibration-key";
    rq.scene = "ucs";
    rq.params = {{"kn", 1e9}};
    rq.seed = 7;
    dem::store::RunResult result;
    result.outcomes = {{"E", 3e8}};
    REQUIRE(db.complete_run(db.claim_run(rq, 60), result));
  }
  // Written back as schema version 4 stored them: scene 'uniaxial', and the study's keys hashed
  // over that scene name ("<scene>\n<parameters>").
  {
    using namespace dem::store::sqlite;
    Connection c(path, OpenMode::read_write_create);
    std::vector<std::pair<std::int64_t, std::string>> runs;
    {
      Statement st = c.prepare("SELECT r.run_id, r.params_json FROM runs r JOIN campaigns c USING (campaign_id) "
                               "WHERE c.kind = 'sweep'");
      while (st.step()) runs.emplace_back(st.column_int64(0), st.column_text(1));
    }
    REQUIRE(runs.size() == 2);
    for (const auto& [id, params] : runs) {
      Statement up = c.prepare("UPDATE runs SET run_key = ?2 WHERE run_id = ?1");
      up.bind(1, id).bind(2, dem::stable_hash("uniaxial\n" + params)).run();
    }
    c.exec("UPDATE runs SET scene = 'uniaxial'; UPDATE schema_info SET value = '4' WHERE key = 'schema_version'");
  }
  ResultsDb db(path);
  CHECK(db.schema_version() == 5);
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE scene = 'uniaxial'") == 0);
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE scene = 'ucs'") == 3);
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE run_key = 'calibration-key'") == 1);
  for (const auto& run : plan.runs)
    CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE run_key = ?1", {run.run_key}) == 1);
  CHECK(count(db, "SELECT COUNT(*) FROM lab_summary WHERE scene = 'ucs' AND E IS NOT NULL") == 3);
  // The same sweep runs nothing: every run is found complete under the key it computes now.
  calls = 0;
  REQUIRE(dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, runner, options()).exit_code() == 0);
  CHECK(calls == 0);
  CHECK(count(db, "SELECT COUNT(*) FROM runs") == 3);
}

TEST_CASE("progress of a uniaxial run goes in strain towards max_strain, not in displacement", "[study][sweep][progress]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  const nlohmann::json campaign = nlohmann::json::parse(R"({
    "name": "ucs-progress", "test": "ucs", "spec": {"width": 0.01, "height": 0.02, "d_mean": 0.001},
    "lab": {"max_strain": 0.02}, "parameters": {}, "alpha": [0], "seeds": [1]})");
  const auto plan = make_plan({}, campaign);
  REQUIRE(plan.runs.size() == 1);
  // Ten points at 0.1, 0.2, ... of the strain limit; a line per quarter of the way: at 0.3, 0.6
  // and 0.9. Read as a displacement over the width, every point would be past the end: one line.
  const dem::study::LabRunner runner = [](const dem::study::RunPlan& p, const dem::lab::RunContext& c) {
    for (int k = 1; k <= 10; ++k) c.progress({0.1 * k * p.setup.lab.max_strain, 1e6, 0});
    dem::lab::LabResult r;
    r.test = "ucs";
    r.outcomes = {{"ucs", 1e6}};
    return r;
  };
  std::ostringstream err;
  auto o = options();
  o.progress = &err;
  o.progress_mode = dem::study::ProgressMode::plain;
  o.progress_interval_s = 0;
  o.progress_step = 0.25;
  REQUIRE(dem::study::run_sweep(db, open_campaign(db, plan), plan.runs, runner, o).exit_code() == 0);
  const std::string text = err.str();
  std::size_t lines = 0;
  for (std::size_t at = text.find(" x="); at != std::string::npos; at = text.find(" x=", at + 1)) ++lines;
  INFO(text);
  CHECK(lines == 3);
  CHECK(text.find("x=0.006 ") != std::string::npos);  // 0.3 x 0.02
}
