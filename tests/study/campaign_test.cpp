// Campaign files: what they hold, how scales keep the joint geometry proportional, where the
// micro-parameters come from, and that every bad value is refused naming the field and range.
#include <catch2/catch.hpp>

#include "core/errors.hpp"
#include "study/campaign.hpp"
#include "study_test_support.hpp"

using Catch::Contains;
using dem::InputError;
using dem::study::Campaign;
using dem::study::parse_campaign;
using dem::study::scaled_scene;
using study_test::small_campaign_json;
using study_test::TempDir;

TEST_CASE("the shipped campaign is the paper's four weathering scenarios at a quick and a paper scale", "[study][campaign]") {
  const Campaign c = dem::study::load_campaign(study_test::shipped_campaign());
  CHECK(c.name == "echelon-alpha");
  CHECK(c.alpha == std::vector<double>{0, 5, 10, 20});
  CHECK(c.seeds == std::vector<std::int64_t>{1, 2, 3});
  CHECK(c.default_scale == "quick");
  CHECK(c.parameters.kind == dem::study::ParameterSource::Kind::file);
  CHECK(c.parameters.path == "results/calibrated.json");

  const auto paper = scaled_scene(c, "paper").spec;
  CHECK(paper.width == Approx(0.219));
  CHECK(paper.height == Approx(0.131));
  CHECK(paper.joint_length == Approx(0.03));
  CHECK(paper.joint_inclination_deg == 45);
  CHECK(paper.continuity == Approx(0.6));
  CHECK(paper.normal_stress == Approx(0.1e6));
  CHECK(paper.joint_count == 3);

  const auto quick = scaled_scene(c, "quick").spec;
  CHECK(quick.width == Approx(0.06));
  CHECK(quick.height == Approx(0.036));
  // The joints shrink with the width (l / width as in the paper), the inclination and l/e stay.
  CHECK(quick.joint_length / quick.width == Approx(0.03 / 0.219));
  CHECK(quick.residual_window / quick.width == Approx(0.0015 / 0.219));
  CHECK(quick.continuity == Approx(0.6));
  CHECK(quick.joint_inclination_deg == 45);
  // A few thousand particles: solid area over the mean disk area.
  const double particles =
      quick.width * quick.height / (1 + quick.void_ratio) / (3.14159265 * quick.sizes.d_mean * quick.sizes.d_mean / 4);
  CHECK(particles > 1500);
  CHECK(particles < 5000);
}

TEST_CASE("a scale that sets joint_length keeps it as given", "[study][campaign]") {
  auto j = small_campaign_json();
  j["scales"]["quick"]["joint_length"] = 0.01;
  const Campaign c = parse_campaign(j);
  CHECK(scaled_scene(c, "quick").spec.joint_length == Approx(0.01));
  REQUIRE_THROWS_WITH(scaled_scene(c, "huge"), Contains("scale 'huge' is not defined") && Contains("paper, quick"));
}

TEST_CASE("an unknown field anywhere in a campaign is refused by name", "[study][campaign]") {
  auto typo = small_campaign_json();
  typo["spec"]["widht"] = 0.1;
  REQUIRE_THROWS_WITH(parse_campaign(typo), Contains("unknown field spec.widht") && Contains("width"));

  auto top = small_campaign_json();
  top["seed"] = {1};
  REQUIRE_THROWS_WITH(parse_campaign(top), Contains("unknown field 'seed'") && Contains("seeds"));

  auto lab = small_campaign_json();
  lab["lab"]["threads"] = 4;  // set by the sweep, not by the campaign
  REQUIRE_THROWS_WITH(parse_campaign(lab), Contains("unknown field lab.threads"));

  auto misplaced = small_campaign_json();
  misplaced["spec"]["dt_factor"] = 0.1;  // a lab field under spec
  REQUIRE_THROWS_WITH(parse_campaign(misplaced), Contains("unknown field spec.dt_factor"));

  auto micro = small_campaign_json();
  micro["parameters"] = {{"kn", 3e8}, {"stiffness", 1}};
  REQUIRE_THROWS_AS(parse_campaign(micro), InputError);
  REQUIRE_THROWS_WITH(parse_campaign(micro), Contains("stiffness"));
}

TEST_CASE("an out-of-range or ill-typed value is refused naming the field and its allowed range", "[study][campaign]") {
  auto j = small_campaign_json();
  j["spec"]["void_ratio"] = 1.5;
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("void_ratio = 1.5") && Contains("allowed 0.1 < void_ratio < 1"));

  j = small_campaign_json();
  j["spec"]["joint_count"] = 2.5;
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("joint_count = 2.5") && Contains("an integer 0 <= joint_count <= 50"));

  j = small_campaign_json();
  j["lab"]["dt_factor"] = 1.5;
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("dt_factor = 1.5") && Contains("0 < dt_factor <= 0.7"));

  j = small_campaign_json();
  j["spec"]["joint_inclination_deg"] = 90;
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("-90 < joint_inclination_deg < 90 deg"));

  j = small_campaign_json();
  j["spec"]["axis_band"] = 0.02;  // the quick sample is 3.6 cm high
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("axis_band = 0.02") && Contains("height / 2"));

  j = small_campaign_json();
  j["spec"]["width"] = "wide";
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("spec.width must be a number"));

  j = small_campaign_json();
  j["alpha"] = {0, 120};
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("alpha = 120 is out of range"));

  j = small_campaign_json();
  j["seeds"] = {1, -2};
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("seed = -2 is out of range"));

  j = small_campaign_json();
  j["default_scale"] = "huge";
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("default_scale 'huge'") && Contains("paper, quick"));

  j = small_campaign_json();
  j["scales"]["quick"]["normal_stress"] = -1;
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("scales.quick") && Contains("normal_stress = -1"));

  j = small_campaign_json();
  j["scene"] = "uniaxial";
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("scene must be \"direct_shear\""));
}

TEST_CASE("relations between fields are checked: joints inside the sample, residual window inside the test", "[study][campaign]") {
  auto j = small_campaign_json();
  j["scales"]["quick"]["joint_length"] = 0.03;  // paper-sized joints in a 6 cm sample
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("joints do not fit in the width") && Contains("scale quick"));

  j = small_campaign_json();
  j["scales"]["quick"]["residual_window"] = 0.004;  // longer than 5 % of 6 cm
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("residual_window = 0.004") && Contains("max_strain * width"));

  j = small_campaign_json();
  j["scales"]["quick"]["d_mean"] = 0.005;
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("at least 10 D_max"));
}

TEST_CASE("micro-parameters come from the named file, inline, or Table 1 with a notice", "[study][campaign]") {
  TempDir dir;
  dem::study::ParameterSource s;
  s.path = dir.file("missing.json");
  auto r = dem::study::resolve_parameters(s);
  CHECK(r.source == "Table 1 defaults");
  CHECK_THAT(r.notice, Contains("not found") && Contains("Table 1"));
  CHECK(r.micro.contact.particle.kn == Approx(3.0e8));
  CHECK(r.micro.contact.bond.tensile_strength == Approx(16.6e6));

  s.explicit_path = true;  // --parameters: a missing file is an error
  REQUIRE_THROWS_WITH(dem::study::resolve_parameters(s), Contains("--parameters") && Contains("does not exist"));

  // The calibrated file, bare or wrapped with its metadata.
  s.explicit_path = false;
  s.path = study_test::write_file(dir.file("bare.json"), R"({"kn": 4.0e8, "friction": 0.8})");
  r = dem::study::resolve_parameters(s);
  CHECK(r.notice.empty());
  CHECK(r.source == s.path);
  CHECK(r.micro.contact.particle.kn == Approx(4.0e8));
  CHECK(r.micro.contact.particle.mu == Approx(0.8));
  s.path = study_test::write_file(dir.file("wrapped.json"), R"({"parameters": {"kn": 5.0e8}, "objective": 0.01})");
  CHECK(dem::study::resolve_parameters(s).micro.contact.particle.kn == Approx(5.0e8));

  s.path = study_test::write_file(dir.file("bad.json"), R"({"kn": 4.0e8, "kappa": 1})");
  REQUIRE_THROWS_WITH(dem::study::resolve_parameters(s), Contains("kappa"));
  s.path = study_test::write_file(dir.file("broken.json"), R"({"kn": )");
  REQUIRE_THROWS_WITH(dem::study::resolve_parameters(s), Contains("not valid JSON"));

  s.kind = dem::study::ParameterSource::Kind::inline_object;
  s.object = {{"bond_modulus", 9e6}};
  CHECK(dem::study::resolve_parameters(s).micro.contact.bond.modulus == Approx(9e6));
}
