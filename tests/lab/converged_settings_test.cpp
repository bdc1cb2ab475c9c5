// Converged settings (chosen-<test>.json of `dem converge choose`): what is applied, how a rate
// and a resolution move to another specimen, what the input file keeps, and bad files.
#include <fstream>

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "engine/lab/converged_settings.hpp"
#include "support/temp_dir.hpp"

using namespace dem::lab;
using Catch::Matchers::Contains;

namespace {

nlohmann::json knob(double value, double reference, double error, double cost) {
  return {{"value", value}, {"reference", reference}, {"error", error}, {"cost_ratio", cost}, {"why", "..."}};
}

// As written by `dem converge choose ucs` for a 2.5 x 5 cm specimen at d_mean 0.5 mm.
nlohmann::json chosen_ucs() {
  return {{"test", "ucs"},           {"tolerance", 0.02},      {"loading_speed", 0.025},
          {"dt_factor", 0.5},        {"local_damping", 0.5},   {"d_mean", 0.0005},
          {"particles_across", 50},  {"smaller_side", 0.025},  {"strain_rate", 0.5},
          {"inertial_number", 2e-5}, {"why", "..."},
          {"knobs",
           {{"loading_speed", knob(0.025, 0.00625, 0.0047, 3.4)},
            {"dt_factor", knob(0.5, 0.1, 0.0057, 5.7)},
            {"local_damping", knob(0.5, 0.5, 0.0, 1.0)},
            {"resolution", knob(50, 50, 0.0, 1.0)}}}};
}

}  // namespace

TEST_CASE("converged settings move to another specimen as a strain rate and particles across") {
  const ConvergedSettings c = converged_settings_from_json(chosen_ucs(), "chosen-ucs.json");
  LabSettings lab;  // the defaults 0.05 m/s, 0.2, 0.7
  double d_mean = 1e-3;
  // A 5 x 10 cm specimen: speed = 0.5 /s x 0.10 m, d_mean = 0.05 m / 50.
  const auto lines = apply_converged_settings(c, 0.10, 0.05, GivenLabFields{}, lab, d_mean);
  CHECK(lab.loading_speed == Approx(0.05).epsilon(1e-12));
  CHECK(lab.dt_factor == 0.5);
  CHECK(lab.local_damping == 0.5);
  CHECK(d_mean == Approx(0.001).epsilon(1e-12));
  REQUIRE(lines.size() == 4);
  CHECK_THAT(lines[0], Contains("0.05 m/s") && Contains("strain rate 0.5") && Contains("0.47%"));
  CHECK_THAT(lines[1], Contains("dt_factor 0.5") && Contains("5.7x fewer"));
}

TEST_CASE("fields the input file sets itself are kept, and a coarser resolution is flagged") {
  const ConvergedSettings c = converged_settings_from_json(chosen_ucs(), "chosen-ucs.json");
  LabSettings lab;
  lab.loading_speed = 0.2;
  lab.local_damping = 0.7;
  double d_mean = 2e-3;  // 25 across 5 cm: coarser than the converged 50
  GivenLabFields given;
  given.loading_speed = given.local_damping = given.d_mean = true;
  const auto lines = apply_converged_settings(c, 0.10, 0.05, given, lab, d_mean);
  CHECK(lab.loading_speed == 0.2);
  CHECK(lab.local_damping == 0.7);
  CHECK(lab.dt_factor == 0.5);  // not given: converged
  CHECK(d_mean == 2e-3);
  CHECK_THAT(lines[0], Contains("as given") && Contains("converged 0.05"));
  CHECK_THAT(lines[3], Contains("25 across") && Contains("coarser than the converged 50"));
}

TEST_CASE("the loading control chosen with the rate is applied with it, unless the input sets either") {
  nlohmann::json j = chosen_ucs();
  j["loading"] = "elastic_fast";
  j["knobs"]["loading_speed"]["reference"] = 0.0;  // measured against the zero-rate limit
  const ConvergedSettings c = converged_settings_from_json(j, "chosen-ucs.json");
  REQUIRE(c.loading.has_value());
  CHECK(*c.loading == Loading::elastic_fast);
  LabSettings lab;
  double d_mean = 1e-3;
  const auto lines = apply_converged_settings(c, 0.10, 0.05, GivenLabFields{}, lab, d_mean);
  CHECK(lab.loading == Loading::elastic_fast);
  CHECK(lab.loading_speed == Approx(0.05));
  CHECK_THAT(lines[0], Contains("0.47% from the zero-rate limit") && Contains("than the slowest fixed rate"));
  CHECK_THAT(lines[1], Contains("loading elastic_fast") && !Contains("as given"));
  // A speed of the input's own comes with its own control: fixed stays.
  for (const bool speed_given : {true, false}) {
    LabSettings mine;
    GivenLabFields given;
    given.loading_speed = speed_given;
    given.loading = !speed_given;
    const auto kept = apply_converged_settings(c, 0.10, 0.05, given, mine, d_mean);
    CHECK(mine.loading == Loading::fixed);
    CHECK_THAT(kept[1], Contains("loading fixed as given") && Contains("converged: elastic_fast"));
  }
  // Files without the field (chosen among fixed rates) say nothing; a bad name is refused, naming the file.
  CHECK_FALSE(converged_settings_from_json(chosen_ucs(), "chosen-ucs.json").loading.has_value());
  j["loading"] = "slowly";
  CHECK_THROWS_WITH(converged_settings_from_json(j, "chosen-ucs.json"),
                    Contains("chosen-ucs.json") && Contains("loading") && Contains("elastic_fast"));
}

TEST_CASE("only the knobs with convergence data are applied") {
  nlohmann::json j = chosen_ucs();
  j["knobs"].erase("dt_factor");
  j["knobs"].erase("resolution");
  j["dt_factor"] = 0.2;  // the lab default the chooser kept: not a converged value
  const ConvergedSettings c = converged_settings_from_json(j, "chosen-ucs.json");
  CHECK_FALSE(c.dt_factor.has_value());
  CHECK_FALSE(c.particles_across.has_value());
  LabSettings lab;
  lab.dt_factor = 0.3;
  double d_mean = 7e-4;
  const auto lines = apply_converged_settings(c, 0.04, 0.02, GivenLabFields{}, lab, d_mean);
  CHECK(lab.dt_factor == 0.3);
  CHECK(d_mean == 7e-4);
  CHECK(lab.loading_speed == Approx(0.02));
  CHECK(lines.size() == 2);
}

TEST_CASE("malformed converged settings are refused naming the file and the field") {
  nlohmann::json j = chosen_ucs();
  j["dt_factor"] = 0.9;  // beyond the damped stability limit the lab accepts
  CHECK_THROWS_WITH(converged_settings_from_json(j, "x.json"), Contains("x.json") && Contains("dt_factor") &&
                                                                   Contains("(0, 0.7]"));
  j = chosen_ucs();
  j["knobs"]["skin"] = knob(1, 1, 0, 1);
  CHECK_THROWS_WITH(converged_settings_from_json(j, "x.json"), Contains("knobs.skin") && Contains("unknown knob"));
  j = chosen_ucs();
  j.erase("strain_rate");
  CHECK_THROWS_WITH(converged_settings_from_json(j, "x.json"), Contains("strain_rate") && Contains("missing"));
  j = chosen_ucs();
  j["knobs"]["local_damping"].erase("error");
  CHECK_THROWS_AS(converged_settings_from_json(j, "x.json"), dem::InputError);
  j = chosen_ucs();  // a file of before the knob took the lab setting's name
  j["knobs"]["damping"] = j["knobs"]["local_damping"];
  j["knobs"].erase("local_damping");
  CHECK_THROWS_WITH(converged_settings_from_json(j, "x.json"), Contains("knobs.damping") && Contains("'local_damping'"));
  j = chosen_ucs();
  j["knobs"]["loading_rate"] = j["knobs"]["loading_speed"];
  j["knobs"].erase("loading_speed");
  CHECK_THROWS_WITH(converged_settings_from_json(j, "x.json"),
                    Contains("knobs.loading_rate") && Contains("is now 'loading_speed'"));
}

TEST_CASE("converged settings files are found by test name; a missing one is no error") {
  dem::testing::TempDir dir;
  CHECK_FALSE(read_converged_settings(dir.path(), "ucs").has_value());
  std::ofstream(dir.path() / "chosen-ucs.json") << chosen_ucs().dump();
  const auto c = read_converged_settings(dir.path(), "ucs");
  REQUIRE(c.has_value());
  CHECK(c->test == "ucs");
  CHECK(*c->strain_rate == 0.5);
  std::ofstream(dir.path() / "chosen-brazilian.json") << chosen_ucs().dump();  // wrong scene inside
  CHECK_THROWS_WITH(read_converged_settings(dir.path(), "brazilian"), Contains("not 'brazilian'"));
  std::ofstream(dir.path() / "chosen-shear.json") << "{ not json";
  CHECK_THROWS_WITH(read_converged_settings(dir.path(), "shear"), Contains("not valid JSON"));
}

TEST_CASE("a choice its data do not resolve says so where it is applied; older files without the field say nothing") {
  nlohmann::json j = chosen_ucs();
  j["knobs"]["loading_speed"]["resolved"] = false;
  j["knobs"]["loading_speed"]["error_se"] = 0.035;
  j["knobs"]["dt_factor"]["resolved"] = true;
  j["knobs"]["dt_factor"]["error_se"] = 0.001;
  const ConvergedSettings c = converged_settings_from_json(j, "chosen-ucs.json");
  LabSettings lab;
  double d_mean = 1e-3;
  const auto lines = apply_converged_settings(c, 0.10, 0.05, GivenLabFields{}, lab, d_mean);
  REQUIRE(lines.size() == 4);
  CHECK_THAT(lines[0], Contains("not resolved") && Contains("7.5% > 2%") && Contains("more seeds needed"));
  CHECK_THAT(lines[1], !Contains("resolved"));
  const auto old = apply_converged_settings(converged_settings_from_json(chosen_ucs(), "chosen-ucs.json"), 0.10, 0.05,
                                            GivenLabFields{}, lab, d_mean);
  CHECK_THAT(old[0], !Contains("resolved"));
  j["knobs"]["loading_speed"]["resolved"] = "no";
  CHECK_THROWS_WITH(converged_settings_from_json(j, "chosen-ucs.json"),
                    Contains("knobs.loading_speed.resolved") && Contains("true or false"));
}
