// The uniaxial and Brazilian virtual lab tests on small samples: the reported properties
// follow from their curves as defined (E secant at 50% of peak, Poisson over the same range),
// the tests stop after the post-peak drop, and results do not depend on the thread count.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <string>

#include "engine/lab/brazilian.hpp"
#include "engine/lab/lab_registry.hpp"
#include "engine/lab/outcome_units.hpp"
#include "engine/lab/uniaxial.hpp"

using namespace dem::lab;

namespace {
UcsSpec small_ucs() {
  UcsSpec u;
  u.width = 0.02;
  u.height = 0.04;
  return u;
}
LabSettings fast_settings() {
  LabSettings s;
  s.loading_speed = 0.1;
  return s;
}
RunContext threads(int n) {
  RunContext c;
  c.threads = n;
  return c;
}
}  // namespace

TEST_CASE("uniaxial compression: E, Poisson and UCS follow from the recorded curve") {
  const UcsResult r = run_ucs(MicroParams{}, small_ucs(), fast_settings(), 3);
  REQUIRE(r.curve.size() > 10);
  // Secant at 50% of the peak, interpolated here independently.
  const double half = 0.5 * r.ucs;
  double e_strain = 0, lat = 0, prev_s = 0, prev_e = 0, prev_l = 0;
  for (const CurvePoint& p : r.curve) {
    if (p.stress >= half) {
      const double t = (half - prev_s) / (p.stress - prev_s);
      e_strain = prev_e + t * (p.strain - prev_e);
      lat = prev_l + t * (p.lateral_strain - prev_l);
      break;
    }
    prev_s = p.stress, prev_e = p.strain, prev_l = p.lateral_strain;
  }
  REQUIRE(e_strain > 0);
  CHECK(r.youngs_modulus == Approx(half / e_strain).epsilon(1e-9));
  CHECK(r.poisson_ratio == Approx(-lat / e_strain).epsilon(1e-9));
  // A bonded Table 1 rock: E of order 0.1 to 1 GPa, Poisson 0.1 to 0.4, UCS 0.5 to 5 MPa.
  CHECK(r.youngs_modulus > 1e8);
  CHECK(r.youngs_modulus < 1e9);
  CHECK(r.poisson_ratio > 0.1);
  CHECK(r.poisson_ratio < 0.4);
  CHECK(r.ucs > 0.5e6);
  CHECK(r.ucs < 5e6);
  // Cracks start before the peak, and the test stops once the stress fell below 70% of it.
  CHECK(r.crack_init_stress > 0);
  CHECK(r.crack_init_stress < r.ucs);
  CHECK(r.final_stress < 0.7 * r.ucs);
  CHECK(r.curve[r.curve.size() - 3].stress >= 0.7 * r.ucs);  // stops on the second point below
  // Failure counts only grow.
  for (std::size_t k = 1; k < r.curve.size(); ++k) CHECK(r.curve[k].failures.total() >= r.curve[k - 1].failures.total());
  CHECK(static_cast<std::int64_t>(r.failures.size()) == r.curve.back().failures.total());
}

TEST_CASE("uniaxial compression gives the same numbers on one and two threads") {
  const UcsResult one = run_ucs(MicroParams{}, small_ucs(), fast_settings(), 4, threads(1));
  const UcsResult two = run_ucs(MicroParams{}, small_ucs(), fast_settings(), 4, threads(2));
  CHECK(one.youngs_modulus == two.youngs_modulus);
  CHECK(one.poisson_ratio == two.poisson_ratio);
  CHECK(one.ucs == two.ucs);
  CHECK(one.failures.size() == two.failures.size());
  CHECK(one.steps == two.steps);
}

TEST_CASE("Brazilian test: tensile strength 2F/(pi D L), cracks before the peak, stop after the drop") {
  BrazilianSpec b;
  b.diameter = 0.025;
  const BrazilianResult r = run_brazilian(MicroParams{}, b, fast_settings(), 3);
  REQUIRE(r.curve.size() > 5);
  CHECK(r.tensile_strength == Approx(2.0 * r.peak_force / (3.14159265358979 * b.diameter * 1.0)).epsilon(1e-12));
  CHECK(r.tensile_strength > 0.05e6);
  CHECK(r.tensile_strength < 2e6);
  CHECK(r.final_stress < 0.7 * r.tensile_strength);
  REQUIRE(!r.failures.empty());
  CHECK(r.crack_init_stress < r.tensile_strength);
}

TEST_CASE("lab settings out of range are rejected with the field named") {
  using Catch::Matchers::Contains;
  LabSettings s;
  s.dt_factor = 1.5;
  CHECK_THROWS_WITH(run_ucs(MicroParams{}, small_ucs(), s, 1), Contains("dt_factor"));
  s = LabSettings{};
  s.stop_fraction = 1.0;
  CHECK_THROWS_WITH(run_ucs(MicroParams{}, small_ucs(), s, 1), Contains("stop_fraction"));
}

TEST_CASE("the tangent reading of E and nu is the chord between 40 and 60 % of the peak") {
  const UcsResult r = run_ucs(MicroParams{}, small_ucs(), fast_settings(), 3);
  // Interpolated here independently of the lab's crossing().
  auto at = [&](double level) {
    double ps = 0, pe = 0, pl = 0;
    for (const CurvePoint& p : r.curve) {
      if (p.stress >= level) {
        const double t = (level - ps) / (p.stress - ps);
        return std::pair<double, double>{pe + t * (p.strain - pe), pl + t * (p.lateral_strain - pl)};
      }
      ps = p.stress, pe = p.strain, pl = p.lateral_strain;
    }
    return std::pair<double, double>{0, 0};
  };
  const auto [e4, l4] = at(0.4 * r.ucs);
  const auto [e6, l6] = at(0.6 * r.ucs);
  const ElasticProperties t = elastic_properties(r.curve, r.ucs, ModulusRule::tangent_50);
  CHECK(t.youngs_modulus == Approx(0.2 * r.ucs / (e6 - e4)).epsilon(1e-9));
  CHECK(t.poisson_ratio == Approx(-(l6 - l4) / (e6 - e4)).epsilon(1e-9));
  const ElasticProperties s = elastic_properties(r.curve, r.ucs, ModulusRule::secant_50);
  CHECK(s.youngs_modulus == Approx(r.youngs_modulus).epsilon(1e-15));
}

TEST_CASE("the registry runs a uniaxial test and reports its outcomes, the paper's two failure types included") {
  const LabTestType& t = lab_test("ucs", "test");
  const nlohmann::json spec = t.complete_spec({{"width", 0.02}, {"height", 0.04}}, "test");
  const LabResult r = t.run(MicroParams{}, spec, fast_settings(), 3, {});
  const UcsResult u = run_ucs(MicroParams{}, small_ucs(), fast_settings(), 3);
  CHECK(r.outcome("E") == u.youngs_modulus);
  CHECK(r.outcome("ucs") == u.ucs);
  const FailureCounts f = count_failures(u.failures);
  CHECK(r.outcome("failures_tension_side") == static_cast<double>(f.tensile + f.tst));
  CHECK(r.outcome("failures_compression_side") == static_cast<double>(f.compressive + f.cst));
  CHECK(r.outcome("failures_tension_side") + r.outcome("failures_compression_side") == r.outcome("failures_total"));
  CHECK(r.failure_x.size() == r.failures.size());
  // A spec field out of range or unknown is refused naming it.
  CHECK_THROWS_WITH(t.complete_spec({{"width", -1.0}}, "spec"), Catch::Matchers::Contains("width = -1"));
  CHECK_THROWS_WITH(t.complete_spec({{"widht", 0.02}}, "spec"), Catch::Matchers::Contains("widht"));
  CHECK_THROWS_WITH(t.complete_spec({{"width", 0.005}}, "spec"), Catch::Matchers::Contains("10 d_mean"));
}

TEST_CASE("every outcome a registered test declares is in what its run returns", "[lab][registry]") {
  // A small specimen of each test, through the registry as study and dem lab run it.
  const std::map<std::string, nlohmann::json> small = {
      {"ucs", {{"width", 0.01}, {"height", 0.02}, {"d_mean", 0.001}}},
      {"brazilian", {{"diameter", 0.02}, {"d_mean", 0.001}}},
      {"direct_shear",
       {{"width", 0.03}, {"height", 0.018}, {"joint_count", 2}, {"joint_length", 0.006}, {"residual_window", 0.0006}}}};
  LabSettings lab;
  lab.dt_factor = 0.5;
  lab.max_strain = 0.2;
  for (const std::string& name : lab_test_names()) {
    INFO(name);
    const LabTestType& t = lab_test(name, "test");
    REQUIRE(small.count(name));
    const LabResult r = t.run(MicroParams{}, t.complete_spec(small.at(name), "test"), lab, 1, RunContext{});
    CHECK(r.test == name);
    CHECK(r.abscissa == t.abscissa.name);
    for (const auto& o : t.outcomes) {
      INFO(o);
      CHECK(r.outcomes.count(o) == 1);
    }
    for (const auto& o : t.key_outcomes) {
      INFO(o);
      REQUIRE(r.outcomes.count(o) == 1);
      CHECK(std::isfinite(r.outcomes.at(o)));
    }
    // Every outcome a run returns has its unit and meaning in the one catalogue.
    for (const auto& [o, value] : r.outcomes) {
      INFO(o);
      REQUIRE(find_outcome(o) != nullptr);
      CHECK_FALSE(find_outcome(o)->unit.empty());
    }
  }
}

TEST_CASE("outcomes print in the units rock mechanics writes them", "[lab][registry]") {
  CHECK(format_outcome("E", 0.2514e9) == "0.2514 GPa");
  CHECK(format_outcome("tensile", 0.328e6) == "0.328 MPa");
  CHECK(format_outcome("peak_displacement", 0.00125) == "1.25 mm");
  CHECK(format_outcome("nu", 0.32351) == "0.3235");
  CHECK(format_outcome("failures_total", 1634.5, 5) == "1634.5");
  CHECK(format_outcome("not_an_outcome", 2.5) == "2.5");
  // One entry per name.
  for (const auto& o : outcome_catalogue()) CHECK(find_outcome(o.name) == &o);
}

TEST_CASE("elastic_fast loading: the uniaxial test of the fixed rate in fewer steps") {
  // docs/speed-accuracy.md, 9a: fast while the tangent stiffness holds, the reference speed once
  // damage begins. On a 3 x 6 cm sample (30 particles across; on the 2 x 4 cm one the noise of
  // the tangent ends the fast stage at once) at a slow base speed the properties stay those of
  // the fixed control at that speed: E and nu are read in the fast stage, the peak in the slow.
  UcsSpec spec;
  spec.width = 0.03;
  spec.height = 0.06;
  LabSettings fixed;
  fixed.loading_speed = 0.015;
  fixed.dt_factor = 0.5;
  LabSettings adaptive = fixed;
  adaptive.loading = Loading::elastic_fast;
  const UcsResult f = run_ucs(MicroParams{}, spec, fixed, 3);
  const UcsResult a = run_ucs(MicroParams{}, spec, adaptive, 3);
  INFO("steps " << f.steps << " fixed, " << a.steps << " elastic_fast; UCS " << f.ucs << ", " << a.ucs
                << "; crack initiation " << f.crack_init_stress << ", " << a.crack_init_stress);
  // The first failure comes in the fast stage; read at its step, not at the next record, the
  // crack initiation stress is the fixed control's within a few per cent.
  CHECK(a.crack_init_stress == Approx(f.crack_init_stress).epsilon(0.03));  // measured +1.1 %
  CHECK(a.youngs_modulus == Approx(f.youngs_modulus).epsilon(0.02));
  CHECK(a.poisson_ratio == Approx(f.poisson_ratio).epsilon(0.03));
  CHECK(a.ucs == Approx(f.ucs).epsilon(0.03));
  CHECK(static_cast<double>(a.steps) < 0.7 * static_cast<double>(f.steps));
}
