#include "calibrate/objective.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/statistics.hpp"

namespace dem::calibrate {

double mean(const std::vector<double>& v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : seed_statistics(v).mean;
}

double sample_sd(const std::vector<double>& v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : seed_statistics(v).sd;
}

PropertyArray relative_errors(const PropertyArray& dem, const std::array<Target, kPropertyCount>& targets) {
  PropertyArray rel{};
  for (int k = 0; k < kPropertyCount; ++k) rel[k] = (dem[k] - targets[k].value) / targets[k].value;
  return rel;
}

double objective(const PropertyArray& rel, const std::array<Target, kPropertyCount>& targets) {
  double f = 0;
  for (int k = 0; k < kPropertyCount; ++k) f += targets[k].weight * rel[k] * rel[k];
  return f;
}

bool within_tolerance(double rel_error, const Target& target) { return std::fabs(rel_error) <= target.tolerance; }

bool within_tolerance(const PropertyArray& rel, const std::array<Target, kPropertyCount>& targets) {
  for (int k = 0; k < kPropertyCount; ++k)
    if (!within_tolerance(rel[k], targets[k])) return false;
  return true;
}

double stop_value(const std::array<Target, kPropertyCount>& targets) {
  double v = std::numeric_limits<double>::infinity();
  for (const Target& t : targets) v = std::min(v, t.weight * t.tolerance * t.tolerance);
  return v;
}

double failure_penalty(const std::vector<double>& objectives, const std::array<Target, kPropertyCount>& targets) {
  double floor = 0;
  for (const Target& t : targets) floor += t.weight;
  double worst = 0;
  for (double f : objectives)
    if (std::isfinite(f)) worst = std::max(worst, f);
  return std::max(floor, 2.0 * worst);
}

const char* name(HoldoutVerdict v) {
  switch (v) {
    case HoldoutVerdict::met: return "met";
    case HoldoutVerdict::within_noise: return "within noise";
    case HoldoutVerdict::missed: return "missed";
  }
  return "missed";
}

HoldoutVerdict holdout_verdict(double rel_error, double scatter, std::size_t n, const Target& target) {
  if (within_tolerance(rel_error, target)) return HoldoutVerdict::met;
  if (!std::isfinite(rel_error) || n < 2) return HoldoutVerdict::missed;  // no standard error to speak of
  const double rel_se = standard_error(scatter, n) / std::fabs(target.value);
  return std::fabs(rel_error) - target.tolerance < 2.0 * rel_se ? HoldoutVerdict::within_noise : HoldoutVerdict::missed;
}

HoldoutVerdict holdout_verdict(const PropertyArray& rel_errors, const PropertyArray& scatter, const TestSeeds& seeds,
                               const std::array<Target, kPropertyCount>& targets) {
  HoldoutVerdict worst = HoldoutVerdict::met;
  for (Property p : kProperties) {
    const auto k = static_cast<std::size_t>(p);
    worst = std::max(worst, holdout_verdict(rel_errors[k], scatter[k], seeds.count(p), targets[k]));
  }
  return worst;
}

double standard_error(double scatter, std::size_t n) {
  return n > 0 ? scatter / std::sqrt(static_cast<double>(n)) : 0.0;
}

bool resolved(double scatter, std::size_t n, const Target& target) {
  return n > 1 && standard_error(scatter, n) <= 0.5 * target.tolerance * std::fabs(target.value);
}

long seeds_to_resolve(double scatter, const Target& target) {
  const double ratio = 2.0 * scatter / (target.tolerance * std::fabs(target.value));
  return std::max(2L, static_cast<long>(std::ceil(ratio * ratio - 1e-9)));
}

bool within_margin(const PropertyArray& rel, const PropertyArray& scatter, const TestSeeds& seeds,
                   const std::array<Target, kPropertyCount>& targets, double margin) {
  for (Property p : kProperties) {
    const auto k = static_cast<std::size_t>(p);
    const double se = standard_error(scatter[k], seeds.count(p)) / std::fabs(targets[k].value);
    if (!(std::fabs(rel[k]) + margin * se <= targets[k].tolerance)) return false;
  }
  return true;
}

bool all_resolved(const PropertyArray& scatter, const TestSeeds& seeds, const std::array<Target, kPropertyCount>& targets) {
  for (Property p : kProperties) {
    const auto k = static_cast<std::size_t>(p);
    if (!resolved(scatter[k], seeds.count(p), targets[k])) return false;
  }
  return true;
}

}  // namespace dem::calibrate
