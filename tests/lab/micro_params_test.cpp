// The micro-parameter set: Table 1 defaults, JSON round trip, errors that name the field.
#include <catch2/catch.hpp>

#include "core/errors.hpp"
#include "lab/micro_params.hpp"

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
  for (const auto& name : micro_param_names()) CHECK(get_param(q, name) == get_param(p, name));
  CHECK(q.contact.particle.kn == 1.5e8);
}

TEST_CASE("bad micro-parameter JSON is rejected with the field named") {
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(micro_params_from_json(nlohmann::json{{"kn_typo", 1.0}}), Contains("kn_typo"));
  CHECK_THROWS_WITH(micro_params_from_json(nlohmann::json{{"kn", "stiff"}}), Contains("kn"));
  CHECK_THROWS_AS(micro_params_from_json(nlohmann::json{{"kn", -1.0}}), dem::InputError);
  CHECK_THROWS_WITH(micro_params_from_json(nlohmann::json{{"density", 0.0}}), Contains("density"));
  CHECK_THROWS_WITH(micro_params_from_json(nlohmann::json{{"alpha", 0.9}}), Contains("alpha"));
}
