// Campaign files: what they hold, how scales keep the joint geometry proportional, where the
// micro-parameters come from, and that every bad value is refused naming the field and range.
#include <catch2/catch.hpp>

#include "common/errors.hpp"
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
  CHECK(c.base.test == "direct_shear");
  CHECK(c.alpha == std::vector<double>{0, 5, 10, 20});
  CHECK(c.seeds == std::vector<std::int64_t>{1, 2, 3});
  CHECK(c.default_scale == "quick");
  CHECK(c.parameters.kind == dem::study::ParameterSource::Kind::file);
  CHECK(c.parameters.path == "results/calibrated.json");

  const auto paper = scaled_scene(c, "paper").spec;
  CHECK(paper["width"] == Approx(0.219));
  CHECK(paper["height"] == Approx(0.131));
  CHECK(paper["joint_length"] == Approx(0.03));
  CHECK(paper["joint_inclination_deg"] == 45);
  CHECK(paper["continuity"] == Approx(0.6));
  CHECK(paper["normal_stress"] == Approx(0.1e6));
  CHECK(paper["joint_count"] == 3);

  const auto quick = scaled_scene(c, "quick").spec;
  CHECK(quick["width"] == Approx(0.06));
  CHECK(quick["height"] == Approx(0.036));
  // The scale gives the joints and the residual window in proportion to the width (l / width as
  // in the paper); the inclination and l/e stay.
  CHECK(quick["joint_length"].get<double>() / 0.06 == Approx(0.03 / 0.219));
  CHECK(quick["residual_window"].get<double>() / 0.06 == Approx(0.0015 / 0.219));
  CHECK(quick["continuity"] == Approx(0.6));
  CHECK(quick["joint_inclination_deg"] == 45);
  // A few thousand particles: solid area over the mean disk area.
  const double d = quick["d_mean"].get<double>();
  const double particles = 0.06 * 0.036 / (1 + quick["void_ratio"].get<double>()) / (3.14159265 * d * d / 4);
  CHECK(particles > 1500);
  CHECK(particles < 5000);
}

TEST_CASE("a scale sets the fields it gives; an unknown scale is refused", "[study][campaign]") {
  auto j = small_campaign_json();
  j["scales"]["quick"]["joint_length"] = 0.01;
  const Campaign c = parse_campaign(j);
  CHECK(scaled_scene(c, "quick").spec["joint_length"] == Approx(0.01));
  REQUIRE_THROWS_WITH(scaled_scene(c, "huge"), Contains("unknown scale 'huge'") && Contains("paper, quick"));
}

TEST_CASE("a campaign may run any lab test of the registry", "[study][campaign]") {
  auto j = small_campaign_json();
  j["test"] = "ucs";
  j["spec"] = {{"width", 0.02}, {"height", 0.04}};
  j.erase("scales");
  j.erase("default_scale");
  const Campaign c = parse_campaign(j);
  CHECK(c.base.test == "ucs");
  CHECK(c.base.spec["width"] == 0.02);
  CHECK(c.base.spec.contains("modulus"));
  j["test"] = "triaxial";
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("unknown lab test 'triaxial'") && Contains("direct_shear"));
}

TEST_CASE("an unknown field anywhere in a campaign is refused by name", "[study][campaign]") {
  auto typo = small_campaign_json();
  typo["spec"]["widht"] = 0.1;
  REQUIRE_THROWS_WITH(parse_campaign(typo), Contains("unknown direct_shear field 'widht'") && Contains("width"));

  auto top = small_campaign_json();
  top["seed"] = {1};
  REQUIRE_THROWS_WITH(parse_campaign(top), Contains("unknown field 'seed'") && Contains("seeds"));

  auto lab = small_campaign_json();
  lab["lab"]["threads"] = 4;  // a run setting, not part of the campaign
  REQUIRE_THROWS_WITH(parse_campaign(lab), Contains("unknown lab setting 'threads'"));

  auto misplaced = small_campaign_json();
  misplaced["spec"]["dt_factor"] = 0.1;  // a lab field under spec
  REQUIRE_THROWS_WITH(parse_campaign(misplaced), Contains("unknown direct_shear field 'dt_factor'"));

  auto micro = small_campaign_json();
  micro["parameters"] = {{"kn", 3e8}, {"stiffness", 1}};
  REQUIRE_THROWS_AS(parse_campaign(micro), InputError);
  REQUIRE_THROWS_WITH(parse_campaign(micro), Contains("stiffness"));

  auto nameless = small_campaign_json();
  nameless.erase("name");
  REQUIRE_THROWS_WITH(parse_campaign(nameless), Contains("name is missing"));
  auto dots = small_campaign_json();
  dots["name"] = "..";
  REQUIRE_THROWS_WITH(parse_campaign(dots), Contains("name '..'"));
}

TEST_CASE("an out-of-range or ill-typed value is refused naming the field and its allowed range", "[study][campaign]") {
  auto j = small_campaign_json();
  j["spec"]["void_ratio"] = 1.5;
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("void_ratio = 1.5") && Contains("allowed 0.17 <= void_ratio <= 1"));

  j = small_campaign_json();
  j["spec"]["void_ratio"] = 0.15;  // the engine's own lower bound is the only one
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("void_ratio = 0.15") && Contains("0.17 <= void_ratio"));

  j = small_campaign_json();
  j["spec"]["joint_count"] = 2.5;
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("joint_count") && Contains("integer"));

  j = small_campaign_json();
  j["lab"]["dt_factor"] = 1.5;
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("dt_factor = 1.5") && Contains("0 < dt_factor <= 0.7"));

  j = small_campaign_json();
  j["spec"]["joint_inclination_deg"] = 90;
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("-90 < joint_inclination_deg < 90 deg"));

  j = small_campaign_json();
  j["spec"]["width"] = "wide";
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("width: expected a number"));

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
}

TEST_CASE("relations between fields are checked: joints inside the sample", "[study][campaign]") {
  auto j = small_campaign_json();
  j["scales"]["quick"]["joint_length"] = 0.03;  // paper-sized joints in a 6 cm sample
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("joints do not fit in the width") && Contains("scales.quick"));

  j = small_campaign_json();
  j["scales"]["quick"]["d_mean"] = 0.005;
  REQUIRE_THROWS_WITH(parse_campaign(j), Contains("at least 10 D_max"));
}

TEST_CASE("micro-parameters come from the named file, inline, or Table 1 when asked for", "[study][campaign]") {
  TempDir dir;
  dem::study::ParameterSource s;
  // A missing file is an error that says how to make it or how to ask for Table 1.
  s.path = dir.file("missing.json");
  REQUIRE_THROWS_WITH(dem::study::resolve_parameters(s), Contains("campaign parameters") && Contains("does not exist") &&
                                                             Contains("--parameters table1"));
  s.explicit_path = true;
  REQUIRE_THROWS_WITH(dem::study::resolve_parameters(s), Contains("--parameters") && Contains("does not exist"));
  s.kind = dem::study::ParameterSource::Kind::table1;
  auto r = dem::study::resolve_parameters(s);
  CHECK(r.source == "Table 1 defaults");
  CHECK(r.micro.contact.particle.kn == Approx(3.0e8));
  CHECK(r.micro.contact.bond.tensile_strength == Approx(16.6e6));
  s.kind = dem::study::ParameterSource::Kind::file;

  // The calibrated file, bare or wrapped with its metadata.
  s.explicit_path = false;
  s.path = study_test::write_file(dir.file("bare.json"), R"({"kn": 4.0e8, "friction": 0.8})");
  r = dem::study::resolve_parameters(s);
  CHECK(r.notice.empty());
  CHECK(r.source == s.path);
  CHECK(r.micro.contact.particle.kn == Approx(4.0e8));
  CHECK(r.micro.contact.particle.mu == Approx(0.8));
  s.path = study_test::write_file(dir.file("wrapped.json"),
                                  R"({"parameters": {"kn": 5.0e8}, "calibration": {"objective": 0.01}})");
  CHECK(dem::study::resolve_parameters(s).micro.contact.particle.kn == Approx(5.0e8));
  // The rule of every command (lab::parameters_file_from_json): nothing else beside them.
  s.path = study_test::write_file(dir.file("extra.json"), R"({"parameters": {"kn": 5.0e8}, "objective": 0.01})");
  REQUIRE_THROWS_WITH(dem::study::resolve_parameters(s), Contains("not \"objective\""));

  s.path = study_test::write_file(dir.file("bad.json"), R"({"kn": 4.0e8, "kappa": 1})");
  REQUIRE_THROWS_WITH(dem::study::resolve_parameters(s), Contains("kappa"));
  s.path = study_test::write_file(dir.file("broken.json"), R"({"kn": )");
  REQUIRE_THROWS_WITH(dem::study::resolve_parameters(s), Contains("not valid JSON"));

  s.kind = dem::study::ParameterSource::Kind::inline_object;
  s.object = {{"bond_modulus", 9e6}};
  CHECK(dem::study::resolve_parameters(s).micro.contact.bond.modulus == Approx(9e6));
}

TEST_CASE("a calibration that did not meet its targets is refused unless accepted, and then named", "[study][campaign]") {
  TempDir dir;
  dem::study::ParameterSource s;
  s.path = study_test::write_file(
      dir.file("calibrated.json"),
      R"({"parameters": {"kn": 4.5e8}, "calibration": {"targets_met": false, "result": "budget exhausted"}})");
  REQUIRE_THROWS_WITH(dem::study::resolve_parameters(s),
                      Contains("did not meet its targets") && Contains("budget exhausted") && Contains("--accept-unmet"));
  s.accept_unmet = true;
  const auto r = dem::study::resolve_parameters(s);
  CHECK(r.micro.contact.particle.kn == Approx(4.5e8));
  CHECK_THAT(r.notice, Contains("did not meet its targets"));
  // a met calibration runs without a word
  s.accept_unmet = false;
  s.path = study_test::write_file(dir.file("met.json"),
                                  R"({"parameters": {"kn": 4.6e8}, "calibration": {"targets_met": true}})");
  const auto met = dem::study::resolve_parameters(s);
  CHECK(met.micro.contact.particle.kn == Approx(4.6e8));
  CHECK(met.notice.empty());
}
