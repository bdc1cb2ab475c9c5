// The uniaxial and Brazilian virtual lab tests on small samples: the reported properties
// follow from their curves as defined (E secant at 50% of peak, Poisson over the same range),
// the tests stop after the post-peak drop, and results do not depend on the thread count.
#include <catch2/catch.hpp>

#include <omp.h>

#include "lab/macro_tests.hpp"

using namespace dem::lab;

namespace {
UcsSpec small_ucs() {
  UcsSpec u;
  u.width = 0.02;
  u.height = 0.04;
  return u;
}
LabSettings fast_settings(int threads) {
  LabSettings s;
  s.loading_speed = 0.1;
  s.threads = threads;
  return s;
}
}  // namespace

TEST_CASE("uniaxial compression: E, Poisson and UCS follow from the recorded curve") {
  const UcsResult r = run_ucs(MicroParams{}, small_ucs(), fast_settings(1), 3);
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
  const UcsResult one = run_ucs(MicroParams{}, small_ucs(), fast_settings(1), 4);
  const UcsResult two = run_ucs(MicroParams{}, small_ucs(), fast_settings(2), 4);
  omp_set_num_threads(omp_get_num_procs());
  CHECK(one.youngs_modulus == two.youngs_modulus);
  CHECK(one.poisson_ratio == two.poisson_ratio);
  CHECK(one.ucs == two.ucs);
  CHECK(one.failures.size() == two.failures.size());
  CHECK(one.steps == two.steps);
}

TEST_CASE("Brazilian test: tensile strength 2F/(pi D L), cracks before the peak, stop after the drop") {
  BrazilianSpec b;
  b.diameter = 0.025;
  const BrazilianResult r = run_brazilian(MicroParams{}, b, fast_settings(1), 3);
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
