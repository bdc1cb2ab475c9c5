// Curve landmarks: the crack initiation stress is the stress at the step of the first bond
// failure, interpolated between the records that bracket it, so that it does not grow with the
// stress a record interval spans (a fast loading speed).
#include <catch2/catch.hpp>

#include "engine/lab/curve_landmarks.hpp"

using namespace dem;
using namespace dem::lab;

namespace {

BondFailure failure_at(std::int64_t step) {
  BondFailure f;
  f.step = step;
  return f;
}

}  // namespace

TEST_CASE("the stress at the first failure is interpolated at its step between the bracketing records") {
  // Records at steps 1000 (1.0 MPa) and 1200 (1.8 MPa); failures at steps 1050 and 1150: the
  // first of the interval is at a quarter of it, 1.0 + 0.25 x 0.8 = 1.2 MPa.
  const std::vector<BondFailure> f = {failure_at(1050), failure_at(1150)};
  CHECK(stress_at_first_failure(f, 1000, 1.0e6, 1200, 1.8e6) == Approx(1.2e6));
  // At the record's own step: its stress.
  CHECK(stress_at_first_failure({failure_at(1200)}, 1000, 1.0e6, 1200, 1.8e6) == Approx(1.8e6));
  // Failures before the interval (broken before the test) are not the first of it: the record's stress.
  CHECK(stress_at_first_failure({failure_at(400)}, 1000, 1.0e6, 1200, 1.8e6) == 1.8e6);
  CHECK(stress_at_first_failure({}, 1000, 1.0e6, 1200, 1.8e6) == 1.8e6);
  // An earlier failure before step0 does not hide one inside the interval.
  CHECK(stress_at_first_failure({failure_at(400), failure_at(1100)}, 1000, 1.0e6, 1200, 1.8e6) == Approx(1.4e6));
}

TEST_CASE("landmarks: crack initiation from the first point that counts a failure, the peak strictly above") {
  CurveLandmarks m;
  CHECK(m.add(0.001, 1.0e6, 0, 0.05, RecordInterval{800, 1000, 0.0, nullptr}));
  CHECK_FALSE(m.cracked);
  // The first point with failures: the first one at a quarter of its interval, 1.0 + 0.25 x 0.8.
  const std::vector<BondFailure> first = {failure_at(1050), failure_at(1190)};
  CHECK(m.add(0.002, 1.8e6, 2, 0.05, RecordInterval{1000, 1200, 1.0e6, &first}));
  CHECK(m.cracked);
  CHECK(m.crack_init_stress == 1.2e6);
  // Equal: not a new peak; a later interval's failures do not move the crack initiation.
  const std::vector<BondFailure> later = {failure_at(1050), failure_at(1190), failure_at(1300)};
  CHECK_FALSE(m.add(0.003, 1.8e6, 5, 0.4, RecordInterval{1200, 1400, 9.9e6, &later}));
  CHECK(m.crack_init_stress == 1.2e6);
  CHECK(m.peak_stress == 1.8e6);
  CHECK(m.peak_x == 0.002);
  CHECK(m.peak_speed == 0.05);
}
