#pragma once
// Axis mapping and tick generation, free of any drawing so it can be tested without pixels.
#include <optional>
#include <string>
#include <vector>

namespace dem::plot {

// The value interval an axis shows. For a log axis lo > 0.
struct AxisRange {
  double lo = 0, hi = 1;
  bool log = false;
};

// Range covering `values` (non-finite ones ignored; on a log axis also values <= 0), padded by
// a few percent and rounded outwards to nice numbers: a fifth of the tick step (a quarter for
// 2-steps) on linear axes, 1-2-5 values on log axes. The padding never crosses zero when all data lie on one side of it, so a curve that
// starts at the origin starts on the frame. A given `min`/`max` is used exactly.
// No usable data gives [0, 1] (log: [1, 10]). Throws std::runtime_error for min >= max, or a
// log axis with a bound <= 0.
AxisRange auto_range(const std::vector<double>& values, bool log, std::optional<double> min,
                     std::optional<double> max);

// Tick step for a linear axis over [lo, hi]: a 1-2-5 value giving 4 to 10 ticks (about 6).
double nice_step(double lo, double hi);

// Tick positions, all within the range. Linear: multiples of nice_step. Log: decades (thinned to
// at most 10), with 2 and 5 added when the range spans two decades or less, and linear nice
// ticks when even that gives fewer than two.
std::vector<double> nice_ticks(const AxisRange& range);

// Maps v to pixels: range.lo → pixel_lo, range.hi → pixel_hi, linearly or in log10. Gives NaN
// for v <= 0 on a log axis (and for non-finite v), which callers treat as a gap.
double to_pixel(double v, const AxisRange& range, double pixel_lo, double pixel_hi);

// Compact tick label: "0", "0.2", "15", "2.5e+06", "1e-05". With step > 0 the label carries just
// enough digits to tell ticks `step` apart (values within step*1e-6 of zero print as "0") and
// is scientific when step >= 1e5 or step < 1e-3, so all labels of an axis share one notation.
// With step <= 0 (log axes) up to six significant digits, scientific for |v| >= 1e5 or < 1e-3.
std::string tick_label(double v, double step = 0);

// Labels for an axis's ticks in one notation. Linear: tick_label with the axis's step. Log:
// decades outside [1e-3, 1e5) come as "10^-7", to be drawn with a superscript exponent;
// otherwise plain labels, all scientific if any would be.
std::vector<std::string> tick_labels(const AxisRange& range, const std::vector<double>& ticks);

}  // namespace dem::plot
