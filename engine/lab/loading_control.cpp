#include "engine/lab/loading_control.hpp"

#include <algorithm>
#include <cmath>

namespace dem::lab {

LoadingController::LoadingController(const LabSettings& s, std::int64_t failures)
    : adaptive_(s.loading != Loading::fixed),
      hold_after_peak_(s.loading == Loading::adaptive_to_peak),
      by_stiffness_(s.loading == Loading::elastic_fast || s.loading == Loading::residual_fast),
      residual_fast_(s.loading == Loading::residual_fast),
      reference_(s.loading_speed),
      largest_(s.loading != Loading::fixed ? s.speed_factor * s.loading_speed : s.loading_speed),
      slow_(s.slow_utilisation),
      fast_(s.fast_utilisation),
      elastic_share_(s.elastic_share),
      calm_records_(s.calm_records),
      failures_(failures),
      // Start at the reference: the first point measures the specimen before it speeds up.
      speed_(s.loading_speed) {}

double LoadingController::update(double utilisation, std::int64_t failures, bool post_peak, double tangent) {
  if (!adaptive_) return speed_;
  if (residual_fast_) {
    // The stiffest tangent of the rise (before the drop) is the scale of "levelled off".
    if (std::isfinite(tangent) && !post_peak) stiffest_ = std::max(stiffest_, tangent);
    const bool stable = post_peak && std::isfinite(tangent) && std::fabs(tangent) <= (1.0 - elastic_share_) * stiffest_;
    speed_ = stable ? std::min(largest_, 2.0 * speed_) : reference_;
    return speed_;
  }
  if (by_stiffness_) {
    if (std::isfinite(tangent) && !held_) {
      stiffest_ = std::max(stiffest_, tangent);
      held_ = tangent < elastic_share_ * stiffest_;
    }
    held_ = held_ || post_peak;
    speed_ = held_ ? reference_ : std::min(largest_, 2.0 * speed_);
    return speed_;
  }
  since_failure_ = failures > failures_ ? 0 : since_failure_ + 1;
  failures_ = failures;
  held_ = held_ || (hold_after_peak_ && post_peak);
  double target = reference_;
  if (!held_ && since_failure_ >= calm_records_ && utilisation < slow_) {
    // 1 at fast_ and below, 0 at slow_: the exponent of the speed ratio.
    const double t = std::clamp((slow_ - utilisation) / (slow_ - fast_), 0.0, 1.0);
    target = reference_ * std::pow(largest_ / reference_, t);
  }
  speed_ = std::min(target, 2.0 * speed_);
  return speed_;
}

}  // namespace dem::lab
