// The micro-parameter set: Table 1 defaults, JSON round trip, errors that name the field.
#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "engine/lab/micro_params.hpp"

using namespace dem::lab;

TEST_CASE("micro-parameter defaults are the paper's Table 1") {
  const MicroParams p;
  CHECK(get_param(p, "kn") == 3.0e8);
  CHECK(get_param(p, "ks") == 1.2e8);
  CHECK(get_param(p, "friction") == 1.0);
  CHECK(get_param(p, "rolling_coefficient") == 1.5);
  CHECK(get_param(p, "density") == 2700.0);
  CHECK(get_param(p, "bond_modulus") == 8.27e6);
  CHECK(get_param(p, "bond_compressive_strength") == 232.4e6);
  CHECK(get_param(p, "bond_tensile_strength") == 16.6e6);
  CHECK(get_param(p, "spreading_ratio") == 0.15);
}

TEST_CASE("micro-parameters survive a JSON round trip field by field") {
  MicroParams p;
  set_param(p, "kn", 1.5e8);
  set_param(p, "bond_tensile_strength", 9e6);
  const MicroParams q = micro_params_from_json(to_json(p));
  CHECK(to_json(q) == to_json(p));
  CHECK(q.contact.particle.kn == 1.5e8);
}

TEST_CASE("bad micro-parameter JSON is rejected with the field named") {
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(micro_params_from_json(nlohmann::json{{"kn_typo", 1.0}}), Contains("kn_typo"));
  CHECK_THROWS_WITH(micro_params_from_json(nlohmann::json{{"kn", "stiff"}}), Contains("kn"));
  CHECK_THROWS_AS(micro_params_from_json(nlohmann::json{{"kn", -1.0}}), dem::InputError);
  CHECK_THROWS_WITH(micro_params_from_json(nlohmann::json{{"density", 0.0}}), Contains("density"));
  // alpha is a test condition, not a micro-parameter.
  CHECK_THROWS_WITH(micro_params_from_json(nlohmann::json{{"alpha", 0.1}}), Contains("unknown micro-parameter 'alpha'"));
  // A model option takes one of its names.
  CHECK_THROWS_WITH(micro_params_from_json(nlohmann::json{{"envelope", "round"}}),
                    Contains("envelope = 'round' is out of range: allowed one of printed, closed"));
  CHECK_THROWS_WITH(micro_params_from_json(nlohmann::json{{"envelope", 1}}), Contains("envelope"));
  // Messages use the names of the input, not the symbols of the paper.
  CHECK_THROWS_WITH(micro_params_from_json(nlohmann::json{{"friction", -1.0}}),
                    Contains("friction = -1 is out of range: allowed 0 <= friction"));
  CHECK_THROWS_WITH(micro_params_from_json(nlohmann::json{{"bond_modulus", 1e-9 * -1}}), Contains("bond_modulus = -1e-09"));
}

TEST_CASE("model options survive a JSON round trip") {
  MicroParams p;
  micro_schema().set_text(p, "envelope", "closed", "test");
  micro_schema().set_text(p, "bond_thickness", "edge_gap", "test");
  micro_schema().set_text(p, "thickness_width", "weathered", "test");
  micro_schema().set_text(p, "bond_contacts", "coordination", "test");
  const MicroParams q = micro_params_from_json(to_json(p));
  CHECK(q.contact.bond.envelope == dem::BondEnvelope::closed);
  CHECK(q.contact.bond.thickness_rule == dem::BondThickness::edge_gap);
  CHECK(q.contact.bond.thickness_width == dem::ThicknessWidth::weathered);
  CHECK(q.bonding.contacts == BondContacts::coordination);
  CHECK(to_json(q) == to_json(p));
}

TEST_CASE("a parameters file is plain micro-parameters or a calibrated.json, read alike by every command",
          "[lab][parameters]") {
  using dem::lab::parameters_file_from_json;
  const nlohmann::json plain = {{"kn", 4e8}};
  CHECK(parameters_file_from_json(plain, "p.json").micro.contact.particle.kn == 4e8);
  CHECK(parameters_file_from_json(plain, "p.json").calibration.is_null());
  CHECK(parameters_file_from_json(plain, "p.json").unmet().empty());

  const nlohmann::json met = {{"parameters", {{"kn", 5e8}}}, {"calibration", {{"targets_met", true}, {"result", "targets met"}}}};
  CHECK(parameters_file_from_json(met, "c.json").micro.contact.particle.kn == 5e8);
  CHECK(parameters_file_from_json(met, "c.json").unmet().empty());
  const nlohmann::json unmet = {{"parameters", {{"kn", 5e8}}},
                                {"calibration", {{"targets_met", false}, {"result", "budget exhausted"}}}};
  CHECK(parameters_file_from_json(unmet, "c.json").unmet() == "budget exhausted");

  CHECK_THROWS_WITH(parameters_file_from_json({{"parameters", {{"kn", 5e8}}}, {"notes", "x"}}, "c.json"),
                    Catch::Contains("c.json") && Catch::Contains("only \"calibration\" is allowed, not \"notes\""));
  CHECK_THROWS_WITH(parameters_file_from_json({{"parameters", {{"kappa", 1}}}}, "c.json"),
                    Catch::Contains("c.json: parameters") && Catch::Contains("kappa"));
  CHECK_THROWS_WITH(parameters_file_from_json({{"parameters", {{"kn", 5e8}}}, {"calibration", 3}}, "c.json"),
                    Catch::Contains("\"calibration\" must be an object"));
}
