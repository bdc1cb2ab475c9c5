// The summary views: outcomes pivoted into columns per run, and mean and sample standard
// deviation over seeds per swept value; numbers checked against values computed here.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>

#include "store/results_db.hpp"
#include "store_test_support.hpp"

using dem::store::ResultsDb;
using dem::store::RunResult;
using store_test::TempDir;

namespace {

std::int64_t complete(ResultsDb& db, const dem::store::RunRequest& request, std::map<std::string, double> outcomes,
                      double wall_s = 10, std::int64_t particles = 3000) {
  const auto claim = db.claim_run(request, 60);
  RunResult r;
  r.outcomes = std::move(outcomes);
  r.wall_s = wall_s;
  r.particles = particles;
  db.complete_run(claim, r);
  return claim.run_id;
}

std::map<std::string, nlohmann::json> row_as_map(const dem::store::QueryResult& q, std::size_t row) {
  std::map<std::string, nlohmann::json> out;
  for (std::size_t c = 0; c < q.columns.size(); ++c) out[q.columns[c]] = q.rows.at(row).at(c);
  return out;
}

double sample_sd(double a, double b) {
  const double mean = (a + b) / 2;
  return std::sqrt(((a - mean) * (a - mean) + (b - mean) * (b - mean)) / (2 - 1));
}

}  // namespace

TEST_CASE("run_summary and group_summary give per-run outcomes and mean and sample sd over two seeds", "[store]") {
  TempDir dir;
  ResultsDb db(dir.file());
  const auto campaign = db.ensure_campaign("sweep", "weathering", {{"alpha", {10, 20}}}, "0.1.0");
  // Two seeds at alpha = 10 %, one at alpha = 20 %.
  const std::map<std::string, double> seed1 = {
      {"crack_init_stress", 1.20e6}, {"peak_stress", 3.10e6}, {"peak_displacement", 2.1e-4},
      {"residual_stress", 1.05e6},   {"failures_total", 400}, {"failures_tensile", 250},
      {"failures_compressive", 30},  {"failures_tst", 80},    {"failures_cst", 40},
      {"cst_ratio", 0.10},           {"compression_side_ratio", 0.175}, {"bridge_cst_axis_share", 0.6}};
  std::map<std::string, double> seed2 = seed1;
  seed2["crack_init_stress"] = 1.50e6;
  seed2["peak_stress"] = 3.40e6;
  seed2["residual_stress"] = 1.25e6;
  seed2["cst_ratio"] = 0.16;
  seed2["compression_side_ratio"] = 0.22;
  const auto run1 = complete(db, store_test::direct_shear_request(campaign, "a10s1", 10, 1), seed1, 11.0, 3100);
  complete(db, store_test::direct_shear_request(campaign, "a10s2", 10, 2), seed2);
  complete(db, store_test::direct_shear_request(campaign, "a20s1", 20, 1), seed1);
  // Neither a failed direct shear run nor a complete uniaxial run belongs in these views.
  const auto failed = db.claim_run(store_test::direct_shear_request(campaign, "a10s3", 10, 3), 60);
  db.fail_run(failed, "blow-up");
  auto uniaxial = store_test::direct_shear_request(campaign, "uni", 10, 1);
  uniaxial.scene = "ucs";
  complete(db, uniaxial, {{"peak_stress", 9e9}});

  const auto runs = db.query("SELECT * FROM run_summary ORDER BY alpha, seed");
  REQUIRE(runs.rows.size() == 3);
  const auto first = row_as_map(runs, 0);
  CHECK(first.at("run_id") == run1);
  CHECK(first.at("campaign_id") == campaign);
  CHECK(first.at("campaign") == "weathering");
  CHECK(first.at("alpha") == 10.0);
  CHECK(first.at("seed") == 1);
  CHECK(first.at("normal_stress") == 1e6);
  CHECK(first.at("scale") == "small");
  for (const auto& [name, value] : seed1) CHECK(first.at(name) == value);
  CHECK(first.at("wall_s") == 11.0);
  CHECK(first.at("particles") == 3100);

  const auto alpha = db.query("SELECT * FROM group_summary ORDER BY alpha");
  REQUIRE(alpha.rows.size() == 2);
  const auto a10 = row_as_map(alpha, 0);
  CHECK(a10.at("campaign") == "weathering");
  CHECK(a10.at("alpha") == 10.0);
  CHECK(a10.at("normal_stress") == 1e6);
  CHECK(a10.at("scale") == "small");
  CHECK(a10.at("runs") == 2);
  CHECK(a10.at("parameter_set") == "p1");
  CHECK(a10.at("group_key") == "alpha=10");
  for (const char* name : {"crack_init_stress", "peak_stress", "residual_stress", "cst_ratio", "compression_side_ratio"}) {
    INFO(name);
    const double a = seed1.at(name), b = seed2.at(name);
    CHECK(a10.at(std::string(name) + "_mean").get<double>() == Approx((a + b) / 2).epsilon(1e-12));
    CHECK(a10.at(std::string(name) + "_sd").get<double>() == Approx(sample_sd(a, b)).epsilon(1e-12));
  }
  const auto a20 = row_as_map(alpha, 1);
  CHECK(a20.at("runs") == 1);
  CHECK(a20.at("peak_stress_mean") == seed1.at("peak_stress"));
  CHECK(a20.at("peak_stress_sd").is_null());
  CHECK(a20.at("cst_ratio_sd").is_null());
}

TEST_CASE("lab_summary pivots the Table 2 outcomes of complete runs that report any of them, whatever their scene",
          "[store]") {
  TempDir dir;
  ResultsDb db(dir.file());
  const auto campaign = db.ensure_campaign("calibration", "cal", {{"targets", {1, 2}}}, "0.1.0");
  const auto evaluation = db.begin_evaluation(campaign, 0, "e0", {{"kn", 1e9}}, {0.5});
  auto uniaxial = store_test::direct_shear_request(campaign, "u1", 0, 7);
  uniaxial.scene = "ucs";
  uniaxial.evaluation_id = evaluation;
  auto brazilian = uniaxial;
  brazilian.scene = "brazilian";
  brazilian.run_key = "b1";
  const auto u =
      complete(db, uniaxial, {{"E", 2.0e9}, {"nu", 0.25}, {"ucs", 5.0e6}, {"crack_init_stress", 2.0e6}}, 5, 2000);
  const auto b = complete(db, brazilian, {{"tensile", 0.6e6}}, 3, 1500);
  complete(db, store_test::direct_shear_request(campaign, "ds", 0, 7), {{"peak_stress", 1}});
  // A scene no view names (a future triaxial test, say) is listed by what it reports.
  auto triaxial = uniaxial;
  triaxial.scene = "triaxial";
  triaxial.run_key = "t1";
  triaxial.evaluation_id.reset();
  const auto t = complete(db, triaxial, {{"E", 3.0e9}, {"peak_stress", 9.0e6}}, 4, 1000);

  const auto lab = db.query("SELECT * FROM lab_summary ORDER BY run_id");
  CHECK(lab.columns == std::vector<std::string>{"run_id", "campaign_id", "evaluation_id", "scene", "parameter_set",
                                                "group_key", "seed", "E", "nu", "ucs", "tensile", "crack_init_stress",
                                                "wall_s", "particles"});
  REQUIRE(lab.rows.size() == 3);
  CHECK(lab.rows[0] == std::vector<nlohmann::json>{u, campaign, evaluation, "ucs", "p1", "alpha=0", 7, 2.0e9, 0.25,
                                                   5.0e6, nullptr, 2.0e6, 5.0, 2000});
  CHECK(lab.rows[1] == std::vector<nlohmann::json>{b, campaign, evaluation, "brazilian", "p1", "alpha=0", 7, nullptr,
                                                   nullptr, nullptr, 0.6e6, nullptr, 3.0, 1500});
  CHECK(lab.rows[2] == std::vector<nlohmann::json>{t, campaign, nullptr, "triaxial", "p1", "alpha=0", 7, 3.0e9, nullptr,
                                                   nullptr, nullptr, nullptr, 4.0, 1000});
}

TEST_CASE("summaries keep apart what differs but the seed: two frictions, two parameter sets, two groups", "[store]") {
  TempDir dir;
  ResultsDb db(dir.file());
  const auto campaign = db.ensure_campaign("sweep", "weathering", {{"alpha", {0}}}, "0.1.0");
  // alpha 0 with friction 0.5 and 1.0, two seeds each; and a second parameter set at friction 1.0.
  int k = 0;
  for (const char* friction : {"0.5", "1"})
    for (int seed : {1, 2}) {
      auto r = store_test::direct_shear_request(campaign, "f" + std::to_string(k++), 0, seed);
      r.group_key = std::string("alpha=0 friction=") + friction;
      r.coordinates = {{"alpha", 0}, {"friction", std::stod(friction)}, {"seed", seed}};
      complete(db, r, {{"peak_stress", (friction[0] == '1' ? 2.0e6 : 1.0e6) + seed}});
    }
  auto other = store_test::direct_shear_request(campaign, "other", 0, 1);
  other.group_key = "alpha=0 friction=1";
  other.parameter_set = "p2";
  complete(db, other, {{"peak_stress", 9e6}});

  const auto groups = db.query("SELECT parameter_set, group_key, runs, peak_stress_mean FROM group_summary "
                               "ORDER BY parameter_set, group_key");
  REQUIRE(groups.rows.size() == 3);
  CHECK(groups.rows[0] == std::vector<nlohmann::json>{"p1", "alpha=0 friction=0.5", 2, 1.0e6 + 1.5});
  CHECK(groups.rows[1] == std::vector<nlohmann::json>{"p1", "alpha=0 friction=1", 2, 2.0e6 + 1.5});
  CHECK(groups.rows[2] == std::vector<nlohmann::json>{"p2", "alpha=0 friction=1", 1, 9e6});
  // The generic long form agrees, for any outcome.
  const auto generic = db.query("SELECT runs, mean, sd FROM outcome_summary WHERE parameter_set = 'p1' AND "
                                "group_key = 'alpha=0 friction=0.5' AND outcome = 'peak_stress'");
  REQUIRE(generic.rows.size() == 1);
  CHECK(generic.rows[0][0] == 2);
  CHECK(generic.rows[0][1].get<double>() == Approx(1.0e6 + 1.5));
  CHECK(generic.rows[0][2].get<double>() == Approx(sample_sd(1.0e6 + 1, 1.0e6 + 2)));
  // The swept coordinates are stored long-form, seed included.
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM run_coordinates WHERE name = 'friction'") == 4);
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM run_coordinates WHERE name = 'seed'") == 5);
}
