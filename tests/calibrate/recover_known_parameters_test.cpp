// A real calibration on tiny samples: targets produced by the DEM lab itself at known
// micro-parameters are recovered by the optimiser from Table 1, within the tolerances.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>

#include "calibrate/calibration.hpp"
#include "calibrate/real_model.hpp"
#include "calibrate/spec.hpp"
#include "calibrate_test_support.hpp"

using namespace dem;
using namespace dem::calibrate;

TEST_CASE("a calibration of kn and the bond tensile strength recovers the parameters that made its targets") {
  calibrate_test::TempDir dir;
  // The specimens and settings the calibration runs with, as its spec gives them.
  const nlohmann::json samples = {{"ucs", {{"width", 0.015}, {"height", 0.03}}}, {"brazilian", {{"diameter", 0.015}}}};
  const nlohmann::json lab = {{"loading_speed", 0.1}, {"cache_dir", dir.file("samples")}};
  nlohmann::json j = {
      {"name", "recover-kn-sigma-t"},
      {"targets", {{"E", {{"value", 1.0}}}, {"nu", {{"value", 1.0}}}, {"ucs", {{"value", 1.0}}}, {"tensile", {{"value", 1.0}}}}},
      {"free",
       {{"kn", {{"min", 1.0e8}, {"max", 6.0e8}, {"scale", "log"}}},
        {"bond_tensile_strength", {{"min", 4.0e6}, {"max", 4.0e7}, {"scale", "log"}}}}},
      {"samples", samples},
      {"seeds", {1}},
      {"lab", lab},
      {"budget", {{"max_evaluations", 30}}}};
  const MacroModel model = real_macro_model(parse_spec(j), 1);

  // The truth: kn and sigma_t away from Table 1.
  lab::MicroParams truth;
  truth.contact.particle.kn = 2.0e8;
  truth.contact.bond.tensile_strength = 11.0e6;
  const TestOutcome u = model.run("ucs", truth, 1);
  const TestOutcome b = model.run("brazilian", truth, 1);

  j["targets"] = {{"E", {{"value", u.values.at("E")}, {"tolerance", 0.02}}},
                  {"nu", {{"value", u.values.at("nu")}, {"tolerance", 0.02}}},
                  {"ucs", {{"value", u.values.at("ucs")}, {"tolerance", 0.03}}},
                  {"tensile", {{"value", b.values.at("tensile")}, {"tolerance", 0.03}}}};
  const CalibrationSpec spec = parse_spec(j);
  store::ResultsDb db(dir.file("dem.sqlite"));
  CalibrationOptions options;
  options.db = &db;
  options.threads = 2;
  const CalibrationResult r = run_calibration(spec, model, options);

  REQUIRE(r.best);
  INFO("result " << r.result << " after " << r.history.size() << " evaluations");
  CHECK(r.training_met);
  const lab::MicroParams& found = r.history[static_cast<std::size_t>(*r.best)].params;
  CHECK(found.contact.particle.kn == Approx(2.0e8).epsilon(0.08));
  CHECK(found.contact.bond.tensile_strength == Approx(11.0e6).epsilon(0.08));

  // The holdout check: on packings the fit never saw, the found set behaves as the truth does
  // there. The targets came from one packing, so the truth itself misses them on other
  // packings by the seed scatter; the found set must miss them by the same amounts, within
  // the tolerances.
  REQUIRE(r.holdout.has_value());
  REQUIRE(r.holdout->ok);
  std::array<double, 4> truth_mean{};
  for (std::uint64_t seed : spec.holdout_seeds.all) {
    const TestOutcome hu = model.run("ucs", truth, seed);
    const TestOutcome hb = model.run("brazilian", truth, seed);
    truth_mean[0] += hu.values.at("E");
    truth_mean[1] += hu.values.at("nu");
    truth_mean[2] += hu.values.at("ucs");
    truth_mean[3] += hb.values.at("tensile");
  }
  for (int k = 0; k < 4; ++k) {
    const auto& t = spec.targets[static_cast<std::size_t>(k)];
    const double truth_error = truth_mean[static_cast<std::size_t>(k)] / static_cast<double>(spec.holdout_seeds.all.size()) / t.value - 1;
    INFO("property " << k << ": holdout error " << r.holdout->rel_error[static_cast<std::size_t>(k)] << ", truth's " << truth_error);
    CHECK(std::fabs(r.holdout->rel_error[static_cast<std::size_t>(k)] - truth_error) <= t.tolerance);
  }
}
