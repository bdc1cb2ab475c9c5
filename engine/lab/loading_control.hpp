#pragma once
// The speed of the platens or shear walls of a quasi-static lab test.
//
// A quasi-static test must be slow where the specimen's response depends on the rate: where
// bonds break, and the load they shed must find new paths before the next increment. Elsewhere
// (the elastic rise before the first failure, the calm stretches between failures) a bonded
// packing under local damping follows the load at any moderate speed. The adaptive control
// therefore measures, at every curve point, how close the most loaded bond is to failure (its
// utilisation, bond_utilisation of Eq. 8 and the normal cut-offs) and whether any bond broke:
//   - a failure in the last interval, or fewer than calm_records points since one: the
//     reference speed (loading_speed, the converged quasi-static speed);
//   - otherwise the speed falls geometrically from speed_factor x loading_speed at utilisation
//     <= fast_utilisation to loading_speed at >= slow_utilisation;
//   - it rises by at most a factor 2 per point and drops at once.
// This is the unbalanced-load idea of PFC's servo and YADE's unbalanced force, applied where it
// matters for a bonded rock: not the mean imbalance of the packing, which stays small while a
// single bond reaches its strength, but the margin of the weakest bond. Fixed loading returns
// loading_speed always. adaptive_to_peak holds loading_speed from the first point at which the
// stress is below kPostPeakShare of the peak so far, after cracking: in the direct shear the
// residual stress rises with the shear speed (+18 to +51 % with adaptive on the quick box),
// while the elastic rise and the hardening to the peak do not feel it.
#include <cstdint>

#include "engine/lab/lab_test.hpp"

namespace dem::lab {

// The share of the peak below which the stress counts as dropped past it (adaptive_to_peak).
inline constexpr double kPostPeakShare = 0.97;

class LoadingController {
 public:
  // failures: the simulation's bond failures so far (those before the loading are not new).
  LoadingController(const LabSettings& s, std::int64_t failures);

  double speed() const { return speed_; }

  // After a curve point: the utilisation of the most loaded intact bond, the simulation's bond
  // failures so far, and whether the stress has dropped past the peak (post_peak, see
  // kPostPeakShare). Returns the speed for the next interval.
  double update(double utilisation, std::int64_t failures, bool post_peak = false);

  // Whether update needs the utilisation (the fixed control ignores it, so callers can skip
  // measuring it).
  bool adaptive() const { return adaptive_; }

  // What changes as the test runs (for checkpoints); the rest follows from the settings.
  struct State {
    std::int64_t failures = 0;
    std::int64_t since_failure = 0;
    double speed = 0;
    bool held = false;  // adaptive_to_peak: past the peak, at the reference for good
  };
  State state() const { return {failures_, since_failure_, speed_, held_}; }
  void restore(const State& s) {
    failures_ = s.failures;
    since_failure_ = static_cast<int>(s.since_failure);
    speed_ = s.speed;
    held_ = s.held;
  }

 private:
  bool adaptive_, hold_after_peak_;
  bool held_ = false;
  double reference_, largest_, slow_, fast_;
  int calm_records_;
  std::int64_t failures_;  // at the previous point
  int since_failure_ = 0;
  double speed_;
};

}  // namespace dem::lab
