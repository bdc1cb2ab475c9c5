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
// while the elastic rise and the hardening to the peak do not feel it. elastic_fast moves at
// speed_factor x loading_speed while the specimen is elastic, judged by its stiffness rather than
// by its bonds: the tangent of the curve over the last calm_records points stays at or above
// elastic_share of the stiffest tangent so far. Scattered bonds that break in that stage leave
// the stiffness as it was; from the first drop below the share (damage has begun, the stage
// whose speed sets the strength's rate error) to the end it holds loading_speed.
// residual_fast is the fixed control up to the peak and through the drop after it, where the
// bridges fail; once the stress has dropped past the peak and the curve has levelled off (the
// tangent over the last calm_records points, of either sign, within (1 - elastic_share) of the
// stiffest tangent before the peak) it speeds up, by at most 2x per point to speed_factor x
// loading_speed, and drops back at once when the stress moves faster again or climbs back to
// the peak. Until its first speed-up a run is the fixed run bit for bit, so the two differ
// only in the residual stage.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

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
  // failures so far, whether the stress has dropped past the peak (post_peak, see
  // kPostPeakShare), and the curve's tangent stiffness over the last calm_records points (NaN
  // before there are that many; read by elastic_fast and residual_fast, see tangent_over).
  // Returns the speed for the next interval.
  double update(double utilisation, std::int64_t failures, bool post_peak = false,
                double tangent = std::numeric_limits<double>::quiet_NaN());

  // Whether update needs the utilisation (the fixed control ignores it, so callers can skip
  // measuring it), and whether it needs the tangent.
  bool adaptive() const { return adaptive_; }
  bool by_stiffness() const { return by_stiffness_; }
  int window() const { return calm_records_; }

  // What changes as the test runs (for checkpoints); the rest follows from the settings.
  struct State {
    std::int64_t failures = 0;
    std::int64_t since_failure = 0;
    double speed = 0;
    bool held = false;  // adaptive_to_peak, elastic_fast: at the reference for good
    double stiffest = 0;  // elastic_fast, residual_fast: the largest tangent (residual_fast: before the peak)
  };
  State state() const { return {failures_, since_failure_, speed_, held_, stiffest_}; }
  void restore(const State& s) {
    failures_ = s.failures;
    since_failure_ = static_cast<int>(s.since_failure);
    speed_ = s.speed;
    held_ = s.held;
    stiffest_ = s.stiffest;
  }

 private:
  bool adaptive_, hold_after_peak_, by_stiffness_, residual_fast_;
  bool held_ = false;
  double reference_, largest_, slow_, fast_, elastic_share_;
  double stiffest_ = 0;
  int calm_records_;
  std::int64_t failures_;  // at the previous point
  int since_failure_ = 0;
  double speed_;
};

// The secant slope of a curve over its last `window` intervals (the tangent stiffness the
// elastic_fast and residual_fast controls read), NaN while it has fewer points or no advance in x.
template <class Curve, class X, class Y>
double tangent_over(const Curve& curve, int window, X x, Y y) {
  const std::size_t w = static_cast<std::size_t>(window < 1 ? 1 : window);
  if (curve.size() <= w) return std::numeric_limits<double>::quiet_NaN();
  const auto& a = curve[curve.size() - 1 - w];
  const auto& b = curve.back();
  const double dx = x(b) - x(a);
  return dx > 0 ? (y(b) - y(a)) / dx : std::numeric_limits<double>::quiet_NaN();
}

// The speed for the next interval after a curve point, measuring only what the control's rule
// reads: the most loaded bond's utilisation (adaptive, adaptive_to_peak; a pass over the bonds)
// or the curve's tangent (elastic_fast, residual_fast). x, y: the curve point's abscissa and stress.
template <class Sim, class Curve, class X, class Y>
double next_speed(LoadingController& control, const Sim& sim, const Curve& curve, X x, Y y,
                  std::int64_t failures, bool post_peak) {
  if (control.by_stiffness())
    return control.update(0.0, failures, post_peak, tangent_over(curve, control.window(), x, y));
  return control.update(sim.max_bond_utilisation(), failures, post_peak);
}

}  // namespace dem::lab
