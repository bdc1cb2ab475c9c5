// Calibration evaluations: begun as running, finished as complete (with metrics) or failed
// (with the penalty the optimiser saw), and found again by key so a calibration can resume.
#include <catch2/catch.hpp>

#include "store/results_db.hpp"
#include "store_test_support.hpp"

using Catch::Matchers::Contains;
using dem::store::ResultsDb;
using store_test::TempDir;

TEST_CASE("evaluations round-trip with their parameters, coordinates, objective and metrics", "[store]") {
  TempDir dir;
  ResultsDb db(dir.file());
  const auto campaign = db.ensure_campaign("calibration", "cal", {{"targets", "lab"}}, "0.1.0");
  const nlohmann::json p0 = {{"kn", 1e9}, {"sigma_c", 2e6}}, x0 = {0.25, 0.75};
  const auto e0 = db.begin_evaluation(campaign, 0, "k0", p0, x0);
  db.complete_evaluation(e0, 0.042, {{"ucs", 5.1e6, 0.2e6, 5.0e6, 0.02}, {"E", 2.1e9, 0.1e9, 2.0e9, 0.05}}, 33.5);
  const auto e1 = db.begin_evaluation(campaign, 1, "k1", {{"kn", 2e9}}, {0.5, 0.5});
  db.fail_evaluation(e1, "specimen collapsed", 1e3);
  const auto e2 = db.begin_evaluation(campaign, 2, "k2", {{"kn", 3e9}}, {0.9, 0.1});

  const auto all = db.evaluations(campaign);
  REQUIRE(all.size() == 3);
  CHECK(all[0].evaluation_id == e0);
  CHECK(all[0].idx == 0);
  CHECK(all[0].eval_key == "k0");
  CHECK(all[0].state == "complete");
  CHECK(all[0].params == p0);
  CHECK(all[0].x == x0);
  CHECK(all[0].objective == 0.042);
  CHECK_FALSE(all[0].error.has_value());
  CHECK(all[0].wall_s == 33.5);
  REQUIRE(all[0].metrics.size() == 2);
  CHECK(all[0].metrics[0].name == "E");  // by name
  CHECK(all[0].metrics[0].mean == 2.1e9);
  CHECK(all[0].metrics[0].scatter == 0.1e9);
  CHECK(all[0].metrics[0].target == 2.0e9);
  CHECK(all[0].metrics[0].rel_error == 0.05);
  CHECK(all[0].metrics[1].name == "ucs");
  CHECK(all[0].metrics[1].rel_error == 0.02);

  CHECK(all[1].evaluation_id == e1);
  CHECK(all[1].state == "failed");
  CHECK(all[1].objective == 1e3);
  CHECK(all[1].error == "specimen collapsed");
  CHECK(all[1].metrics.empty());
  CHECK(all[1].wall_s >= 0);

  CHECK(all[2].evaluation_id == e2);
  CHECK(all[2].state == "running");
  CHECK_FALSE(all[2].objective.has_value());
  CHECK(all[2].wall_s == 0);

  const auto other = db.ensure_campaign("calibration", "other", {{"targets", "lab"}}, "0.1.0");
  CHECK(db.evaluations(other).empty());
}

TEST_CASE("find_evaluation finds the latest finished evaluation of a key and ignores running ones", "[store]") {
  TempDir dir;
  ResultsDb db(dir.file());
  const auto campaign = db.ensure_campaign("calibration", "cal", {{"targets", "lab"}}, "0.1.0");
  const auto e0 = db.begin_evaluation(campaign, 0, "same", {{"kn", 1}}, {0.1});
  db.complete_evaluation(e0, 5.0, {{"ucs", 1, 0, 1, 0}}, 1.0);
  const auto e3 = db.begin_evaluation(campaign, 3, "same", {{"kn", 1}}, {0.1});
  db.complete_evaluation(e3, 4.0, {}, 1.0);
  db.begin_evaluation(campaign, 4, "same", {{"kn", 1}}, {0.1});  // still running
  const auto f = db.begin_evaluation(campaign, 5, "bad", {{"kn", 9}}, {0.9});
  db.fail_evaluation(f, "nan", 1e6);
  db.begin_evaluation(campaign, 6, "only-running", {{"kn", 2}}, {0.2});

  const auto found = db.find_evaluation(campaign, "same");
  REQUIRE(found.has_value());
  CHECK(found->evaluation_id == e3);
  CHECK(found->idx == 3);
  CHECK(found->objective == 4.0);
  const auto failed = db.find_evaluation(campaign, "bad");
  REQUIRE(failed.has_value());
  CHECK(failed->state == "failed");
  CHECK(failed->objective == 1e6);
  CHECK_FALSE(db.find_evaluation(campaign, "only-running").has_value());
  CHECK_FALSE(db.find_evaluation(campaign, "never").has_value());
  const auto other = db.ensure_campaign("calibration", "other", {{"targets", "lab"}}, "0.1.0");
  CHECK_FALSE(db.find_evaluation(other, "same").has_value());
}

TEST_CASE("beginning an evaluation at an existing index restarts it as running without its old results", "[store]") {
  TempDir dir;
  ResultsDb db(dir.file());
  const auto campaign = db.ensure_campaign("calibration", "cal", {{"targets", "lab"}}, "0.1.0");
  const auto id = db.begin_evaluation(campaign, 0, "old", {{"kn", 1}}, {0.1});
  db.complete_evaluation(id, 2.0, {{"E", 1, 1, 1, 1}}, 3.0);
  CHECK(db.begin_evaluation(campaign, 0, "new", {{"kn", 2}}, {0.2}) == id);
  const auto all = db.evaluations(campaign);
  REQUIRE(all.size() == 1);
  CHECK(all[0].state == "running");
  CHECK(all[0].eval_key == "new");
  CHECK(all[0].params == nlohmann::json{{"kn", 2}});
  CHECK_FALSE(all[0].objective.has_value());
  CHECK(all[0].metrics.empty());
  CHECK_FALSE(db.find_evaluation(campaign, "old").has_value());
  REQUIRE_THROWS_WITH(db.complete_evaluation(999, 1, {}, 1), Contains("evaluation 999"));
  db.complete_evaluation(id, 1.0, {}, 1.0);
  REQUIRE_THROWS_WITH(db.fail_evaluation(id, "late", 1e3), Contains("not running"));
}
