// Packing seeds per lab test: the Brazilian test may take more seeds than the uniaxial one, and
// every count, mean, standard error and holdout check follows the property's own test.
#include <cmath>
#include <mutex>
#include <set>

#include <catch2/catch.hpp>

#include "calibrate/calibration.hpp"
#include "calibrate/evaluator.hpp"
#include "calibrate/fake_model.hpp"
#include "calibrate/report.hpp"
#include "calibrate_test_support.hpp"
#include "common/errors.hpp"

using Catch::Matchers::Contains;
using namespace dem::calibrate;

namespace {

nlohmann::json shipped_json() {
  return nlohmann::json::parse(R"({"targets": {"E": {"value": 0.28e9}, "nu": {"value": 0.3}, "ucs": {"value": 2.16e6},
      "tensile": {"value": 0.33e6}}, "free": {"kn": {"min": 6e7, "max": 1.5e9}}})");
}

// The fake model recording which (test, seed) it was asked for.
struct RecordingModel {
  std::shared_ptr<std::mutex> lock = std::make_shared<std::mutex>();
  std::shared_ptr<std::multiset<std::pair<std::string, std::uint64_t>>> calls =
      std::make_shared<std::multiset<std::pair<std::string, std::uint64_t>>>();
  MacroModel model() const {
    MacroModel m = fake_macro_model();
    auto inner = m.run;
    auto l = lock;
    auto c = calls;
    m.run = [inner, l, c](const std::string& t, const dem::lab::MicroParams& p, std::uint64_t seed) {
      {
        std::lock_guard<std::mutex> g(*l);
        c->insert({t, seed});
      }
      return inner(t, p, seed);
    };
    return m;
  }
};

}  // namespace

TEST_CASE("seeds may be given per test, as lists or counts, and round-trip", "[calibrate][seeds]") {
  nlohmann::json j = shipped_json();
  j["seeds"] = {{"ucs", 2}, {"brazilian", {1, 2, 3, 4, 5}}};
  j["holdout_seeds"] = {{"ucs", {101}}, {"brazilian", {101, 102, 103}}};
  const CalibrationSpec s = parse_spec(j);
  CHECK(s.seeds.of("ucs") == std::vector<std::uint64_t>{1, 2});
  CHECK(s.seeds.of("brazilian") == std::vector<std::uint64_t>{1, 2, 3, 4, 5});
  CHECK(s.seeds.count(Property::E) == 2);
  CHECK(s.seeds.count(Property::tensile) == 5);
  CHECK(s.seeds.runs() == 7);
  CHECK(s.seeds.text() == "ucs 2, brazilian 5 packing seeds");
  CHECK(s.holdout_seeds.count(Property::ucs) == 1);
  const CalibrationSpec again = parse_spec(to_json(s));
  CHECK(again.seeds.of("brazilian") == s.seeds.of("brazilian"));
  CHECK(again.holdout_seeds.of("ucs") == s.holdout_seeds.of("ucs"));
  // A plain list is one list for every test.
  j["seeds"] = {7, 8};
  const CalibrationSpec plain = parse_spec(j);
  CHECK(plain.seeds.of("ucs") == plain.seeds.of("brazilian"));
  CHECK(to_json(plain.seeds) == nlohmann::json({7, 8}));
}

TEST_CASE("per-test seeds are checked field by field", "[calibrate][seeds]") {
  const auto message = [](const nlohmann::json& j) {
    try {
      parse_spec(j);
    } catch (const dem::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  nlohmann::json j = shipped_json();
  j["seeds"] = {{"ucs", 3}};
  CHECK_THAT(message(j), Contains("seeds.brazilian") && Contains("missing"));
  j["seeds"] = {{"ucs", 3}, {"brazilian", 3}, {"triaxial", 3}};
  CHECK_THAT(message(j), Contains("triaxial"));
  j["seeds"] = {{"ucs", 3}, {"brazilian", {1, 1}}};
  CHECK_THAT(message(j), Contains("seeds.brazilian[1]") && Contains("twice"));
  // A holdout seed may not be a training seed of the same test; another test's is fine.
  j["seeds"] = {{"ucs", 3}, {"brazilian", 10}};
  j["holdout_seeds"] = {{"ucs", {5}}, {"brazilian", {5}}};
  CHECK_THAT(message(j), Contains("holdout_seeds.brazilian[0]") && Contains("training seed of brazilian"));
  j["holdout_seeds"] = {{"ucs", {5}}, {"brazilian", {11}}};
  CHECK(message(j) == "accepted");
}

TEST_CASE("an evaluation runs each test on its own seeds, and each property's statistics use them",
          "[calibrate][seeds]") {
  CalibrationSpec spec = calibrate_test::basic_spec();
  spec.seeds.by_test = {{"ucs", {1, 2}}, {"brazilian", {1, 2, 3, 4, 5}}};
  RecordingModel recording;
  EvaluatorOptions o;
  o.threads = 2;
  Evaluator ev(spec, recording.model(), o);
  const EvaluationRecord r = ev.evaluate(ev.space().start(), "start");
  REQUIRE(r.ok);
  CHECK(r.runs_executed == 7);
  CHECK(recording.calls->count({"ucs", 1}) == 1);
  CHECK(recording.calls->count({"ucs", 3}) == 0);
  CHECK(recording.calls->count({"brazilian", 5}) == 1);
  CHECK(r.per_seed[static_cast<int>(Property::E)].size() == 2);
  CHECK(r.per_seed[static_cast<int>(Property::tensile)].size() == 5);
  // The tensile mean over its five seeds, from the fake model's formula.
  const double noise = FakeModelOptions{}.noise;
  double sum = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) sum += fake_properties(r.params).tensile_strength * fake_seed_factor(seed, 3, noise);
  CHECK(r.mean[static_cast<int>(Property::tensile)] == Approx(sum / 5).epsilon(1e-12));

  // The report's standard errors divide by each property's own count.
  CalibrationResult result;
  result.history = {r};
  result.best = 0;
  const auto j = summary_json(spec, result);
  const double sd_t = r.scatter[static_cast<int>(Property::tensile)], sd_e = r.scatter[static_cast<int>(Property::E)];
  CHECK(j["properties"]["tensile"]["se"].get<double>() == Approx(sd_t / std::sqrt(5.0)));
  CHECK(j["properties"]["E"]["se"].get<double>() == Approx(sd_e / std::sqrt(2.0)));
  CHECK_THAT(summary_table(spec, result), Contains("ucs 2, brazilian 5 packing seeds"));
}

TEST_CASE("the holdout check uses each test's own holdout seeds", "[calibrate][seeds]") {
  CalibrationSpec spec = calibrate_test::basic_spec();
  spec.holdout_seeds.by_test = {{"ucs", {101}}, {"brazilian", {101, 102, 103, 104}}};
  RecordingModel recording;
  const CalibrationResult r = run_calibration(spec, recording.model());
  REQUIRE(r.holdout.has_value());
  CHECK(recording.calls->count({"ucs", 101}) == 1);
  CHECK(recording.calls->count({"ucs", 102}) == 0);
  CHECK(recording.calls->count({"brazilian", 104}) == 1);
  CHECK(r.holdout->per_seed[static_cast<int>(Property::tensile)].size() == 4);
  CHECK_THAT(summary_table(spec, r), Contains("ucs 101; brazilian 101-104"));
}
