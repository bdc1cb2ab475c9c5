#include "plot/axis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace dem::plot {
namespace {

constexpr double kPad = 0.04;  // fraction of the data span added on each side

int tick_count(double lo, double hi, double step) {
  const double eps = 1e-9;
  return static_cast<int>(std::floor(hi / step + eps) - std::ceil(lo / step - eps)) + 1;
}

// Largest / smallest of {1, 2, 5} x 10^k not above / not below v (v > 0).
double floor125(double v) {
  const double e = std::floor(std::log10(v));
  const double p = std::pow(10.0, e);
  const double m = v / p * (1 + 1e-9);
  return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}
double ceil125(double v) {
  const double e = std::floor(std::log10(v));
  const double p = std::pow(10.0, e);
  const double m = v / p * (1 - 1e-9);
  return (m <= 1 ? 1 : m <= 2 ? 2 : m <= 5 ? 5 : 10) * p;
}

void check_bounds(bool log, std::optional<double> min, std::optional<double> max) {
  if (min && !std::isfinite(*min)) throw std::runtime_error("plot: axis minimum is not finite");
  if (max && !std::isfinite(*max)) throw std::runtime_error("plot: axis maximum is not finite");
  if (min && max && !(*min < *max))
    throw std::runtime_error("plot: axis minimum " + std::to_string(*min) + " is not below maximum " +
                             std::to_string(*max));
  if (log && ((min && *min <= 0) || (max && *max <= 0)))
    throw std::runtime_error("plot: a log axis needs positive bounds");
}

AxisRange linear_range(double lo, double hi, std::optional<double> min, std::optional<double> max) {
  if (lo == hi) {
    const double d = lo != 0 ? 0.1 * std::abs(lo) : 1.0;
    lo -= d;
    hi += d;
  }
  const double pad = kPad * (hi - lo);
  double plo = lo - pad, phi = hi + pad;
  if (lo >= 0 && plo < 0) plo = 0;
  if (hi <= 0 && phi > 0) phi = 0;
  // Bounds on a fifth (a quarter for 2-steps) of the tick step: round, yet little waste.
  const double step = nice_step(plo, phi);
  const double mant = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
  const double unit = step * (std::abs(mant - 2) < 1e-6 ? 0.25 : 0.2);
  plo = std::floor(plo / unit + 1e-9) * unit;
  phi = std::ceil(phi / unit - 1e-9) * unit;
  if (std::abs(plo) < 1e-9 * unit) plo = 0;
  if (std::abs(phi) < 1e-9 * unit) phi = 0;
  if (min) plo = *min;
  if (max) phi = *max;
  if (!(phi > plo)) {  // a single given bound beyond all the data
    const double d = plo != 0 ? std::abs(plo) : 1.0;
    if (min) phi = plo + d; else plo = phi - d;
  }
  return {plo, phi, false};
}

AxisRange log_range(double lo, double hi, std::optional<double> min, std::optional<double> max) {
  double l = std::log10(lo), h = std::log10(hi);
  if (l == h) {
    l -= std::log10(2.0);
    h += std::log10(2.0);
  }
  const double pad = kPad * (h - l);
  double plo = floor125(std::pow(10.0, l - pad)), phi = ceil125(std::pow(10.0, h + pad));
  if (min) plo = *min;
  if (max) phi = *max;
  if (!(phi > plo)) {
    if (min) phi = plo * 10; else plo = phi / 10;
  }
  return {plo, phi, true};
}

}  // namespace

AxisRange auto_range(const std::vector<double>& values, bool log, std::optional<double> min,
                     std::optional<double> max) {
  check_bounds(log, min, max);
  if (min && max) return {*min, *max, log};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : values) {
    if (!std::isfinite(v) || (log && v <= 0)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (lo > hi) {  // no usable data: the default window, unpadded, within any given bound
    AxisRange r{log ? 1.0 : 0.0, log ? 10.0 : 1.0, log};
    if (min) r.lo = *min;
    if (max) r.hi = *max;
    if (!(r.hi > r.lo)) {
      if (min) r.hi = log ? r.lo * 10 : r.lo + 1; else r.lo = log ? r.hi / 10 : r.hi - 1;
    }
    return r;
  }
  return log ? log_range(lo, hi, min, max) : linear_range(lo, hi, min, max);
}

double nice_step(double lo, double hi) {
  const double span = hi - lo;
  if (!(span > 0) || !std::isfinite(span)) return 1.0;
  const double base = std::pow(10.0, std::floor(std::log10(span)));
  double best = base;
  int best_score = std::numeric_limits<int>::max();
  for (double decade = base / 100; decade <= base * 10; decade *= 10) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double step = m * decade;
      const int n = tick_count(lo, hi, step);
      // Counts in [4, 10] always beat counts outside; then closeness to 6; ties go to the
      // larger step (fewer, less crowded labels) because it comes later and uses <=.
      const int score = (n >= 4 && n <= 10 ? 0 : 1000) + std::abs(n - 6);
      if (score <= best_score) {
        best_score = score;
        best = step;
      }
    }
  }
  return best;
}

std::vector<double> nice_ticks(const AxisRange& r) {
  std::vector<double> ticks;
  if (!(r.hi > r.lo) || !std::isfinite(r.lo) || !std::isfinite(r.hi)) return ticks;
  auto linear = [&ticks](double lo, double hi) {
    const double step = nice_step(lo, hi);
    const double eps = 1e-9;
    const auto k0 = static_cast<long long>(std::ceil(lo / step - eps));
    const auto k1 = static_cast<long long>(std::floor(hi / step + eps));
    for (long long k = k0; k <= k1; ++k) {
      double v = static_cast<double>(k) * step;
      if (std::abs(v) < step * 1e-9) v = 0;
      ticks.push_back(std::clamp(v, lo, hi));  // only moves ticks that lie within eps
    }
  };
  if (!r.log) {
    linear(r.lo, r.hi);
    return ticks;
  }
  if (r.lo <= 0) return ticks;
  const double eps = 1e-9;
  const int e0 = static_cast<int>(std::ceil(std::log10(r.lo) - eps));
  const int e1 = static_cast<int>(std::floor(std::log10(r.hi) + eps));
  const int decades = e1 - e0 + 1;
  if (decades > 3) {
    int stride = 1;
    for (int s : {1, 2, 3, 5, 10, 20, 50, 100}) {
      stride = s;
      if ((e1 - e0) / s + 1 <= 10) break;
    }
    for (int e = e0; e <= e1; ++e)
      if (((e % stride) + stride) % stride == 0) ticks.push_back(std::clamp(std::pow(10.0, e), r.lo, r.hi));
    return ticks;
  }
  const int f0 = static_cast<int>(std::floor(std::log10(r.lo))) - 1;
  const int f1 = static_cast<int>(std::floor(std::log10(r.hi))) + 1;
  for (int e = f0; e <= f1; ++e)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, e);
      if (v >= r.lo * (1 - eps) && v <= r.hi * (1 + eps)) ticks.push_back(std::clamp(v, r.lo, r.hi));
    }
  if (ticks.size() < 2) {
    ticks.clear();
    linear(r.lo, r.hi);
  }
  return ticks;
}

double to_pixel(double v, const AxisRange& r, double pixel_lo, double pixel_hi) {
  if (!std::isfinite(v)) return std::numeric_limits<double>::quiet_NaN();
  double t;
  if (r.log) {
    if (v <= 0 || r.lo <= 0) return std::numeric_limits<double>::quiet_NaN();
    const double a = std::log10(r.lo), b = std::log10(r.hi);
    t = b != a ? (std::log10(v) - a) / (b - a) : 0.5;
  } else {
    t = r.hi != r.lo ? (v - r.lo) / (r.hi - r.lo) : 0.5;
  }
  return pixel_lo + t * (pixel_hi - pixel_lo);
}

std::string tick_label(double v, double step) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  if (step > 0 && std::abs(v) < step * 1e-6) v = 0;
  if (v == 0) return "0";
  char buf[64];
  const double a = std::abs(v);
  // With a step the choice depends on the step alone, so one axis never mixes notations.
  const double m = step > 0 ? step : a;
  if (m >= 1e5 || m < 1e-3) {
    int decimals = 3;
    if (step > 0)
      decimals = std::clamp(static_cast<int>(std::floor(std::log10(a)) - std::floor(std::log10(step))), 0, 6);
    std::snprintf(buf, sizeof buf, "%.*e", decimals, v);
    // Drop trailing zeros of the mantissa: 2.50e+06 → 2.5e+06, 3.0e+06 → 3e+06.
    std::string s = buf;
    const auto e = s.find('e');
    std::string mant = s.substr(0, e);
    if (mant.find('.') != std::string::npos) {
      while (mant.back() == '0') mant.pop_back();
      if (mant.back() == '.') mant.pop_back();
    }
    return mant + s.substr(e);
  }
  if (step > 0) {
    int decimals = 0;
    while (decimals < 10) {
      const double scaled = step * std::pow(10.0, decimals);
      if (std::abs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled)) break;
      ++decimals;
    }
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  } else {
    std::snprintf(buf, sizeof buf, "%.6g", v);
  }
  return buf;
}

std::vector<std::string> tick_labels(const AxisRange& r, const std::vector<double>& ticks) {
  std::vector<std::string> out;
  if (!r.log) {
    const double step = nice_step(r.lo, r.hi);
    for (double t : ticks) out.push_back(tick_label(t, step));
    return out;
  }
  bool decades = !ticks.empty(), plain = true, sci = false;
  for (double t : ticks) {
    const double e = std::log10(t);
    if (std::abs(e - std::round(e)) > 1e-9) decades = false;
    if (t >= 1e5 || t < 1e-3) plain = false;
  }
  if (decades && !plain) {
    for (double t : ticks) out.push_back("10^" + std::to_string(static_cast<int>(std::lround(std::log10(t)))));
    return out;
  }
  for (double t : ticks) out.push_back(tick_label(t));
  for (const auto& l : out) sci = sci || l.find('e') != std::string::npos;
  if (sci) {  // one notation for the whole axis
    out.clear();
    char buf[64];
    for (double t : ticks) {
      std::snprintf(buf, sizeof buf, "%.2e", t);
      std::string str = buf;
      const auto e = str.find('e');
      std::string mant = str.substr(0, e);
      while (mant.back() == '0') mant.pop_back();
      if (mant.back() == '.') mant.pop_back();
      out.push_back(mant + str.substr(e));
    }
  }
  return out;
}

}  // namespace dem::plot
