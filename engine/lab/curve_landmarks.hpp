#pragma once
// The landmarks every loading curve of the lab reports, found point by point as the test runs:
// the stress at the first bond failure (crack initiation) and the peak, with where it was
// reached and at which loading speed (the quasi-static check is made at that speed).
#include <cstdint>
#include <vector>

#include "engine/core/pair_step.hpp"

namespace dem::lab {

// The stress at the first bond failure after step0, linear between the record before it
// (step0, y0) and the record at step1 that counted it. Records are record_every steps apart, and
// at a fast loading speed one interval spans several per cent of the crack initiation stress:
// the value of the record itself would be biased upwards in proportion to the speed. y1 when no
// failure falls in (step0, step1] (bonds that broke before the test).
inline double stress_at_first_failure(const std::vector<BondFailure>& failures, std::int64_t step0, double y0,
                                      std::int64_t step1, double y1) {
  std::int64_t first = -1;
  for (auto it = failures.rbegin(); it != failures.rend() && it->step > step0; ++it) first = it->step;
  if (first < 0 || step1 <= step0) return y1;
  const double t = static_cast<double>(first - step0) / static_cast<double>(step1 - step0);
  return y0 + t * (y1 - y0);
}

// The record interval that ends at a curve point: its first and last step, the stress at its
// start, and the simulation's bond failures so far (to place the first failure in it).
struct RecordInterval {
  std::int64_t step0 = 0, step1 = 0;
  double stress0 = 0;
  const std::vector<BondFailure>* failures = nullptr;  // none: the point's own stress
};

struct CurveLandmarks {
  bool cracked = false;
  double crack_init_stress = 0;
  double peak_stress = 0, peak_x = 0, peak_speed = 0;  // peak_x: strain or shear displacement

  // One curve point, at the end of `interval`; true when it is a new peak (strictly above the
  // previous one). The first point to count a failure sets the crack initiation stress, at the
  // failure's step within the interval (stress_at_first_failure).
  bool add(double x, double stress, std::int64_t failures, double speed, const RecordInterval& interval) {
    if (!cracked && failures > 0) {
      cracked = true;
      crack_init_stress = interval.failures ? stress_at_first_failure(*interval.failures, interval.step0,
                                                                      interval.stress0, interval.step1, stress)
                                            : stress;
    }
    if (!(stress > peak_stress)) return false;
    peak_stress = stress;
    peak_x = x;
    peak_speed = speed;
    return true;
  }
};

}  // namespace dem::lab
