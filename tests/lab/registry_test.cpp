// The lab-test registry: every test is found by name, completes its spec from the schema
// defaults, refuses bad specs naming the field, and checks a run before it starts.
#include <algorithm>

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "engine/lab/lab_registry.hpp"
#include "engine/lab/direct_shear.hpp"

using namespace dem::lab;
using Catch::Matchers::Contains;

TEST_CASE("the registry holds the uniaxial, Brazilian and direct shear tests by name") {
  CHECK(lab_test_names() == std::vector<std::string>{"ucs", "brazilian", "direct_shear"});
  REQUIRE(find_lab_test("ucs") != nullptr);
  CHECK(find_lab_test("ucs")->name == "ucs");  // the database's scene is the test's name
  CHECK(find_lab_test("uniaxial") == nullptr);
  CHECK(lab_test("direct_shear", "x").key_outcomes == std::vector<std::string>{"peak_stress"});
  CHECK_THROWS_WITH(lab_test("triaxial", "dem lab"),
                    Contains("dem lab: unknown lab test 'triaxial' (allowed: ucs, brazilian, direct_shear)"));
}

TEST_CASE("each test's convergence study measures its key outcomes and outcomes it reports, on a specimen it accepts") {
  for (const std::string& name : lab_test_names()) {
    INFO(name);
    const LabTestType& t = lab_test(name, "x");
    for (const std::string& o : t.key_outcomes)
      CHECK(std::find(t.convergence_outcomes.begin(), t.convergence_outcomes.end(), o) != t.convergence_outcomes.end());
    for (const std::string& o : t.convergence_outcomes)
      CHECK(std::find(t.outcomes.begin(), t.outcomes.end(), o) != t.outcomes.end());
    const nlohmann::json spec = t.complete_spec(t.small_spec, "x");
    CHECK_NOTHROW(t.check(MicroParams{}, spec, LabSettings{}, "x"));
  }
  // The shear study reads the residual at a fixed place, whatever the loading control.
  const LabTestType& shear = lab_test("direct_shear", "x");
  CHECK(shear.complete_spec(shear.small_spec, "x")["residual_at"] == 0.003);
  CHECK(LabSettings{}.max_strain * 0.06 >= 0.003);
}

TEST_CASE("a spec is completed from the schema defaults and keeps what is given") {
  const LabTestType& t = lab_test("direct_shear", "x");
  const nlohmann::json spec = t.complete_spec({{"normal_stress", 0.3e6}, {"alpha", 10}}, "spec");
  CHECK(spec["normal_stress"] == 0.3e6);
  CHECK(spec["alpha"] == Approx(10.0));
  CHECK(spec["width"] == 0.219);
  CHECK(spec["joint_count"] == 3);
  CHECK(spec["d_mean"] == 0.001);
  const SpecimenScale s = t.scale(spec);
  CHECK(s.gauge == 0.131);
  CHECK(s.smaller_side == 0.131);
}

TEST_CASE("bad specs are refused naming the field as written") {
  const LabTestType& t = lab_test("direct_shear", "x");
  CHECK_THROWS_WITH(t.complete_spec({{"joint_count", 2.5}}, "campaign"), Contains("joint_count"));
  CHECK_THROWS_WITH(t.complete_spec({{"void_ratio", 0.15}}, "campaign"),
                    Contains("void_ratio = 0.15 is out of range: allowed 0.17 <= void_ratio <= 1"));
  CHECK_THROWS_WITH(t.complete_spec({{"shear_sense", 0}}, "campaign"), Contains("shear_sense"));
  CHECK_THROWS_WITH(t.complete_spec({{"joint_length", 0.2}}, "campaign"), Contains("do not fit in the width"));
  CHECK_THROWS_WITH(t.complete_spec({{"alpha", 100}}, "campaign"), Contains("alpha = 100"));
}

TEST_CASE("a run is checked against the micro-parameters before it starts: alpha below alpha_critical") {
  const LabTestType& t = lab_test("ucs", "x");
  MicroParams p;
  p.contact.bond.alpha_critical = 0.1;
  const nlohmann::json spec = t.complete_spec({{"alpha", 20}}, "spec");
  CHECK_THROWS_WITH(t.check(p, spec, LabSettings{}, "run"), Contains("alpha = 20 %") && Contains("alpha_critical = 10 %"));
  p.contact.bond.alpha_critical = 0.8;
  CHECK_NOTHROW(t.check(p, spec, LabSettings{}, "run"));
  LabSettings lab;
  lab.dt_factor = 0.9;
  CHECK_THROWS_WITH(t.check(p, spec, lab, "run"), Contains("dt_factor = 0.9 is out of range: allowed 0 < dt_factor <= 0.7"));
}

TEST_CASE("the direct shear residual window must fit in the largest shear displacement") {
  const LabTestType& t = lab_test("direct_shear", "x");
  LabSettings lab;
  lab.max_strain = 0.005;  // 1.1 mm on the 21.9 cm box, shorter than the 1.5 mm window
  CHECK_THROWS_WITH(t.check(MicroParams{}, t.complete_spec({}, "s"), lab, "run"), Contains("residual_window"));
}
