// One evaluation: every seed x both tests (in parallel, combined in seed order), per-property
// mean and seed scatter, failures as recorded penalties, and the database record that lets a
// calibration resume without running anything twice.
#include <sys/wait.h>
#include <unistd.h>

#include <set>

#include <catch2/catch.hpp>

#include "calibrate/evaluator.hpp"
#include "calibrate/fake_model.hpp"
#include "calibrate_test_support.hpp"
#include "store/results_db.hpp"
#include "store/sqlite_handle.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;
using calibrate_test::CountingModel;
using calibrate_test::TempDir;
using namespace dem::calibrate;
using dem::store::ResultsDb;

namespace {

std::int64_t count(const ResultsDb& db, const std::string& sql, const std::vector<nlohmann::json>& params = {}) {
  return db.query(sql, params).rows.at(0).at(0).get<std::int64_t>();
}

void raw_exec(const std::string& path, const std::string& sql) {
  dem::store::sqlite::Connection c(path, dem::store::sqlite::OpenMode::read_write_create);
  c.set_busy_timeout_ms(10'000);
  c.exec(sql);
}

// A pid that certainly belongs to no process: a child that has exited and been reaped.
pid_t dead_pid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

}  // namespace

TEST_CASE("an evaluation runs every seed x both tests and averages each property over the seeds",
          "[calibrate][evaluator]") {
  const CalibrationSpec spec = calibrate_test::basic_spec();
  CountingModel counting;
  EvaluatorOptions o;
  o.threads = 2;
  Evaluator ev(spec, counting.model(), o);
  const auto x = ev.space().start();
  const EvaluationRecord r = ev.evaluate(x, "start");
  CHECK(counting.count() == 6);  // 3 seeds x 2 tests
  CHECK(r.runs_executed == 6);
  REQUIRE(r.ok);
  CHECK(r.index == 0);
  CHECK(r.phase == "start");

  // The expected values straight from the fake model's formulas and seed factors.
  const auto exact = fake_properties(r.params);
  const double noise = FakeModelOptions{}.noise;
  std::vector<double> e, t;
  for (std::uint64_t seed : spec.seeds.all) {
    e.push_back(exact.youngs_modulus * fake_seed_factor(seed, 0, noise));
    t.push_back(exact.tensile_strength * fake_seed_factor(seed, 3, noise));
  }
  REQUIRE(r.per_seed[0].size() == 3);
  for (std::size_t s = 0; s < 3; ++s) CHECK(r.per_seed[0][s] == e[s]);  // in seed order
  CHECK(r.mean[0] == mean(e));
  CHECK(r.scatter[0] == sample_sd(e));
  CHECK(r.mean[3] == mean(t));
  CHECK(r.scatter[3] > 0);
  CHECK_THAT(r.rel_error[0], WithinRel((mean(e) - 0.28e9) / 0.28e9, 1e-12));
  CHECK(r.objective == objective(r.rel_error, spec.targets));
  CHECK_FALSE(r.within_tolerance);  // Table 1 is far from Table 2 in the fake model
}

TEST_CASE("a point met again in the same session is not run again", "[calibrate][evaluator]") {
  const CalibrationSpec spec = calibrate_test::basic_spec();
  CountingModel counting;
  Evaluator ev(spec, counting.model(), {});
  const auto x = ev.space().start();
  const auto first = ev.evaluate(x, "start");
  const auto again = ev.evaluate(x, "local");
  CHECK(counting.count() == 6);
  CHECK(again.duplicate_of == 0);
  CHECK(again.objective == first.objective);
  CHECK(ev.history().size() == 1);
  // within one batch, too
  auto y = x;
  y[0] = 0.9;
  const auto batch = ev.evaluate(std::vector<std::vector<double>>{y, y}, "screen");
  CHECK(counting.count() == 12);
  CHECK(batch[1].duplicate_of == batch[0].index);
  CHECK(ev.history().size() == 2);
}

TEST_CASE("an exception in the model fails the evaluation with its reason and a finite penalty",
          "[calibrate][evaluator]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  const CalibrationSpec spec = calibrate_test::basic_spec();
  CountingModel counting;
  counting.fail = [](const std::string& t, const dem::lab::MicroParams& p, std::uint64_t seed) {
    return t == "ucs" && seed == 2 && p.contact.particle.kn > 5e8;
  };
  EvaluatorOptions o;
  o.db = &db;
  Evaluator ev(spec, counting.model(), o);
  auto x = ev.space().start();
  const auto good = ev.evaluate(x, "start");
  REQUIRE(good.ok);
  x[0] = 0.9;  // kn above 5e8
  const auto bad = ev.evaluate(x, "local");
  CHECK_FALSE(bad.ok);
  CHECK_THAT(bad.error, Contains("ucs seed 2") && Contains("specimen collapsed"));
  CHECK(std::isfinite(bad.objective));
  CHECK(bad.objective == failure_penalty({good.objective}, spec.targets));
  CHECK(bad.objective > good.objective);
  // recorded: the evaluation failed with the reason and the penalty, the run failed with the message
  const auto rows = db.evaluations(ev.campaign_id());
  REQUIRE(rows.size() == 2);
  CHECK(rows[1].state == "failed");
  CHECK(rows[1].objective == bad.objective);
  CHECK_THAT(*rows[1].error, Contains("ucs seed 2"));
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE state = 'failed' AND error = 'specimen collapsed'") == 1);
  // the best point is still the successful one
  CHECK(ev.best() == 0);
}

TEST_CASE("an outcome that is not a positive finite number fails the evaluation", "[calibrate][evaluator]") {
  const CalibrationSpec spec = calibrate_test::basic_spec();
  MacroModel m = fake_macro_model();
  auto inner = m.run;
  m.run = [inner](const std::string& t, const dem::lab::MicroParams& p, std::uint64_t seed) {
    TestOutcome out = inner(t, p, seed);
    if (t == "brazilian") out.values["tensile"] = std::nan("");
    return out;
  };
  Evaluator ev(spec, m, {});
  const auto r = ev.evaluate(ev.space().start(), "start");
  CHECK_FALSE(r.ok);
  CHECK_THAT(r.error, Contains("brazilian seed 1") && Contains("tensile = nan"));
  CHECK(std::isfinite(r.objective));
  CHECK_FALSE(ev.best().has_value());
}

TEST_CASE("the database holds each evaluation with its parameters, metrics and per-seed runs",
          "[calibrate][evaluator]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  const CalibrationSpec spec = calibrate_test::basic_spec();
  EvaluatorOptions o;
  o.db = &db;
  Evaluator ev(spec, fake_macro_model(), o);
  const auto r = ev.evaluate(ev.space().start(), "start");
  const auto rows = db.evaluations(ev.campaign_id());
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].state == "complete");
  CHECK(rows[0].eval_key == r.key);
  CHECK(rows[0].x == nlohmann::json(r.x));
  CHECK(rows[0].params == dem::lab::to_json(r.params));
  CHECK(rows[0].objective == r.objective);
  REQUIRE(rows[0].metrics.size() == 4);
  CHECK(rows[0].metrics[0].name == "E");
  CHECK(rows[0].metrics[0].mean == r.mean[0]);
  CHECK(rows[0].metrics[0].scatter == r.scatter[0]);
  CHECK(rows[0].metrics[0].target == 0.28e9);
  // the six runs, linked to the evaluation, with their seeds and outcomes (the lab_summary view)
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE evaluation_id = ?1 AND state = 'complete'",
              {rows[0].evaluation_id}) == 6);
  const auto lab = db.query("SELECT scene, seed, E, tensile FROM lab_summary ORDER BY scene, seed");
  REQUIRE(lab.rows.size() == 6);
  CHECK(lab.rows[0][0] == "brazilian");
  CHECK(lab.rows[0][1] == 1);
  CHECK(lab.rows[0][3].get<double>() == r.per_seed[3][0]);
  CHECK(lab.rows[3][0] == "ucs");
  CHECK(lab.rows[3][2].get<double>() == r.per_seed[0][0]);
  // the campaign spec carries the model and the code version
  const auto campaign = db.query("SELECT kind, spec_json FROM campaigns");
  CHECK(campaign.rows[0][0] == "calibration");
  const auto stored = nlohmann::json::parse(campaign.rows[0][1].get<std::string>());
  CHECK(stored.at("model") == "fake-v2");
  CHECK(stored.at("calibration").at("name") == "calcarenite-table2");
}

TEST_CASE("a finished evaluation is replayed from the database without running the model",
          "[calibrate][evaluator]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  const CalibrationSpec spec = calibrate_test::basic_spec();
  EvaluatorOptions o;
  o.db = &db;
  CountingModel first;
  EvaluationRecord original;
  {
    Evaluator ev(spec, first.model(), o);
    original = ev.evaluate(ev.space().start(), "start");
  }
  CountingModel second;
  Evaluator ev(spec, second.model(), o);
  const auto replayed = ev.evaluate(ev.space().start(), "start");
  CHECK(second.count() == 0);
  CHECK(replayed.replayed);
  CHECK(replayed.objective == original.objective);
  CHECK(replayed.mean == original.mean);
  CHECK(replayed.scatter == original.scatter);
  CHECK(replayed.rel_error == original.rel_error);
  CHECK(replayed.per_seed == original.per_seed);  // read back from its runs
  CHECK(original.per_seed[0].size() == 3);
  CHECK(replayed.seeds.runs() == spec.seeds.runs());
  CHECK(db.evaluations(ev.campaign_id()).size() == 1);
}

TEST_CASE("after a kill mid-evaluation only the unfinished runs are run again", "[calibrate][evaluator]") {
  TempDir dir;
  const std::string path = dir.file("dem.sqlite");
  const CalibrationSpec spec = calibrate_test::basic_spec();
  EvaluationRecord original;
  {
    ResultsDb db(path);
    EvaluatorOptions o;
    o.db = &db;
    Evaluator ev(spec, fake_macro_model(), o);
    original = ev.evaluate(ev.space().start(), "start");
  }
  // What a kill -9 during the evaluation leaves: the evaluation running, one run running under
  // a process that is gone (fresh heartbeat), one never started.
  const pid_t gone = dead_pid();
  raw_exec(path, "UPDATE evaluations SET state = 'running', objective = NULL, finished_at = NULL;"
                 "DELETE FROM evaluation_metrics;"
                 "UPDATE runs SET state = 'running', heartbeat_at = strftime('%s','now'), pid = " +
                     std::to_string(gone) + " WHERE run_id = 2;"
                                            "DELETE FROM outcomes WHERE run_id = 3; DELETE FROM series WHERE run_id = 3;"
                                            "DELETE FROM runs WHERE run_id = 3;");
  ResultsDb db(path);
  EvaluatorOptions o;
  o.db = &db;
  CountingModel counting;
  Evaluator ev(spec, counting.model(), o);
  const auto resumed = ev.evaluate(ev.space().start(), "start");
  CHECK(counting.count() == 2);  // the run of the dead process and the missing one
  CHECK(resumed.runs_executed == 2);
  CHECK(resumed.runs_reused == 4);
  CHECK_FALSE(resumed.replayed);
  CHECK(resumed.objective == original.objective);
  CHECK(resumed.mean == original.mean);
  const auto rows = db.evaluations(ev.campaign_id());
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].state == "complete");
  CHECK(count(db, "SELECT COUNT(*) FROM runs WHERE state = 'complete'") == 6);
}

TEST_CASE("the same points give bit-identical evaluations whatever the thread count", "[calibrate][evaluator]") {
  const CalibrationSpec spec = calibrate_test::basic_spec();
  const auto points = latin_hypercube(5, spec.dimension(), 7);
  std::vector<std::vector<EvaluationRecord>> runs;
  for (int threads : {1, 2, 5}) {
    EvaluatorOptions o;
    o.threads = threads;
    Evaluator ev(spec, fake_macro_model(), o);
    runs.push_back(ev.evaluate(points, "screen"));
  }
  for (std::size_t k = 1; k < runs.size(); ++k)
    for (std::size_t i = 0; i < points.size(); ++i) {
      CHECK(runs[k][i].objective == runs[0][i].objective);
      CHECK(runs[k][i].per_seed == runs[0][i].per_seed);
      CHECK(runs[k][i].key == runs[0][i].key);
    }
}

TEST_CASE("the Latin hypercube puts one point in every stratum of every dimension, deterministically",
          "[calibrate][evaluator]") {
  const auto a = latin_hypercube(10, 3, 1);
  REQUIRE(a.size() == 10);
  for (int d = 0; d < 3; ++d) {
    std::set<int> strata;
    for (const auto& p : a) {
      CHECK(p[static_cast<std::size_t>(d)] > 0);
      CHECK(p[static_cast<std::size_t>(d)] < 1);
      strata.insert(static_cast<int>(p[static_cast<std::size_t>(d)] * 10));
    }
    CHECK(strata.size() == 10);
  }
  CHECK(latin_hypercube(10, 3, 1) == a);
  CHECK(latin_hypercube(10, 3, 2) != a);
}

TEST_CASE("evaluation keys depend on the parameters to 12 digits and on the spec", "[calibrate][evaluator]") {
  const CalibrationSpec spec = calibrate_test::basic_spec();
  Evaluator ev(spec, fake_macro_model(), {});
  dem::lab::MicroParams p = spec.base;
  const std::string k = ev.evaluation_key(p);
  p.contact.particle.kn *= 1 + 1e-14;  // below 12 significant digits
  CHECK(ev.evaluation_key(p) == k);
  p.contact.particle.kn *= 1 + 1e-9;
  CHECK(ev.evaluation_key(p) != k);
  CalibrationSpec other = spec;
  other.targets[0].value = 0.3e9;
  Evaluator ev2(other, fake_macro_model(), {});
  CHECK(ev2.evaluation_key(spec.base) != ev.evaluation_key(spec.base));
  // the budget does not change the identity
  CalibrationSpec longer = spec;
  longer.budget.max_evaluations = 500;
  Evaluator ev3(longer, fake_macro_model(), {});
  CHECK(ev3.evaluation_key(spec.base) == ev.evaluation_key(spec.base));
  // run keys differ by test and seed
  CHECK(ev.run_key("ucs", spec.base, 1) != ev.run_key("brazilian", spec.base, 1));
  CHECK(ev.run_key("ucs", spec.base, 1) != ev.run_key("ucs", spec.base, 2));
}
