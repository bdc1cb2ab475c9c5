// Normalised coordinates: [0, 1] per free parameter, linear or in log10, round trips, snapping.
#include <cmath>

#include <catch2/catch.hpp>

#include "calibrate/parameter_space.hpp"
#include "calibrate_test_support.hpp"

using Catch::Matchers::WithinRel;
using namespace dem::calibrate;

namespace {

ParameterSpace space() {
  FreeParameter kn{"kn", 1e7, 1e9, Scale::log, 1e8};
  FreeParameter mu{"friction", 0.2, 1.2, Scale::linear, 1.0};
  return ParameterSpace({kn, mu}, dem::lab::MicroParams{});
}

}  // namespace

TEST_CASE("the ends of the unit interval are the bounds", "[calibrate][space]") {
  const ParameterSpace s = space();
  CHECK(s.to_value(0, 0.0) == 1e7);
  CHECK(s.to_value(0, 1.0) == 1e9);
  CHECK(s.to_value(1, 0.0) == 0.2);
  CHECK(s.to_value(1, 1.0) == 1.2);
  CHECK(s.to_value(0, -0.5) == 1e7);  // clamped
  CHECK(s.to_value(1, 7.0) == 1.2);
}

TEST_CASE("a log-scaled coordinate is linear in log10 of the value", "[calibrate][space]") {
  const ParameterSpace s = space();
  CHECK_THAT(s.to_value(0, 0.5), WithinRel(1e8, 1e-12));   // the geometric mean of 1e7 and 1e9
  CHECK_THAT(s.to_value(0, 0.25), WithinRel(std::pow(10.0, 7.5), 1e-12));
  CHECK_THAT(s.to_unit(0, 1e8), WithinRel(0.5, 1e-12));
  CHECK_THAT(s.to_value(1, 0.5), WithinRel(0.7, 1e-12));   // linear: the arithmetic mean
}

TEST_CASE("coordinates and values round-trip on both scales", "[calibrate][space]") {
  const ParameterSpace s = space();
  for (double u : {0.0, 0.1, 0.333, 0.5, 0.9, 1.0}) {
    for (int i = 0; i < 2; ++i) {
      const double v = s.to_value(i, u);
      CHECK(std::fabs(s.to_unit(i, v) - u) < 1e-11);
      CHECK(s.to_value(i, s.to_unit(i, v)) == v);  // snapped values are fixed points
    }
  }
}

TEST_CASE("physical values are snapped to 12 significant digits", "[calibrate][space]") {
  CHECK(snap12(1.23456789012345e8) == 1.23456789012e8);
  CHECK(snap12(0.0) == 0.0);
  const ParameterSpace s = space();
  const double v = s.to_value(0, 0.123456789);
  CHECK(snap12(v) == v);
}

TEST_CASE("to_params sets only the free parameters", "[calibrate][space]") {
  const ParameterSpace s = space();
  const dem::lab::MicroParams p = s.to_params({0.5, 0.0});
  CHECK_THAT(p.contact.particle.kn, WithinRel(1e8, 1e-12));
  CHECK(p.contact.particle.mu == 0.2);
  CHECK(p.contact.particle.ks == dem::lab::MicroParams{}.contact.particle.ks);
  CHECK(p.contact.bond.modulus == dem::lab::MicroParams{}.contact.bond.modulus);
  CHECK_THROWS_AS(s.to_params({0.5}), std::invalid_argument);
}

TEST_CASE("the start coordinates of the shipped spec map back to Table 1", "[calibrate][space]") {
  const CalibrationSpec spec = calibrate_test::basic_spec();
  const ParameterSpace s(spec);
  const auto x = s.start();
  REQUIRE(x.size() == 6);
  for (double u : x) {
    CHECK(u > 0);
    CHECK(u < 1);
  }
  // bounds are Table 1 x 0.2 .. x 5, so Table 1 sits in the middle of each log range
  for (std::size_t k = 0; k < 5; ++k) CHECK_THAT(x[k], WithinRel(0.5, 1e-9));
  // c_s = 1.5 on the linear range [1, 4]
  CHECK_THAT(x[5], WithinRel((1.5 - 1.0) / 3.0, 1e-9));
  const auto p = s.to_params(x);
  CHECK_THAT(p.contact.particle.kn, WithinRel(3.0e8, 1e-11));
  CHECK_THAT(p.contact.bond.tensile_strength, WithinRel(16.6e6, 1e-11));
}
