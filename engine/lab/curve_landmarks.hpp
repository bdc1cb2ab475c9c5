#pragma once
// The landmarks every loading curve of the lab reports, found point by point as the test runs:
// the stress at the first bond failure (crack initiation) and the peak, with where it was
// reached and at which loading speed (the quasi-static check is made at that speed).
#include <cstdint>

namespace dem::lab {

struct CurveLandmarks {
  bool cracked = false;
  double crack_init_stress = 0;
  double peak_stress = 0, peak_x = 0, peak_speed = 0;  // peak_x: strain or shear displacement

  // One curve point; true when it is a new peak (strictly above the previous one).
  bool add(double x, double stress, std::int64_t failures, double speed) {
    if (!cracked && failures > 0) {
      cracked = true;
      crack_init_stress = stress;
    }
    if (!(stress > peak_stress)) return false;
    peak_stress = stress;
    peak_x = x;
    peak_speed = speed;
    return true;
  }
};

}  // namespace dem::lab
