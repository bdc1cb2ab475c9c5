#include "plot/color.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace dem::plot {

Color palette(int k) {
  // Okabe–Ito order, with its yellow (unreadable on white) swapped for a brown.
  static constexpr std::array<std::uint32_t, 8> hex = {0x0072B2, 0xD55E00, 0x009E73, 0xCC79A7,
                                                       0xE69F00, 0x56B4E9, 0x000000, 0x8C564B};
  const int n = static_cast<int>(hex.size());
  return rgb(hex[static_cast<std::size_t>(((k % n) + n) % n)]);
}

namespace {
struct Lab {
  double l, a, b;
};
Lab to_lab(const Color& c) {
  const auto linear = [](double u) { return u <= 0.04045 ? u / 12.92 : std::pow((u + 0.055) / 1.055, 2.4); };
  const double r = linear(c.r), g = linear(c.g), b = linear(c.b);
  const double x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
  const double y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
  const double z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
  const auto f = [](double t) { return t > 216.0 / 24389 ? std::cbrt(t) : (24389.0 / 27 * t + 16) / 116; };
  return {116 * f(y) - 16, 500 * (f(x) - f(y)), 200 * (f(y) - f(z))};
}
}  // namespace

double color_difference(const Color& a, const Color& b) {
  const Lab p = to_lab(a), q = to_lab(b);
  return std::sqrt((p.l - q.l) * (p.l - q.l) + (p.a - q.a) * (p.a - q.a) + (p.b - q.b) * (p.b - q.b));
}

Color viridis(double t) {
  // Every 17th entry of matplotlib's 256-entry viridis table (CC0); linear interpolation
  // between them differs from the full table by well under one 8-bit level.
  static constexpr std::array<std::array<double, 3>, 16> stops = {{
      {0.267004, 0.004874, 0.329415}, {0.282656, 0.100196, 0.422160},
      {0.277134, 0.185228, 0.489898}, {0.253935, 0.265254, 0.529983},
      {0.221989, 0.339161, 0.548752}, {0.190631, 0.407061, 0.556089},
      {0.163625, 0.471133, 0.558148}, {0.139147, 0.533812, 0.555298},
      {0.120565, 0.596422, 0.543611}, {0.134692, 0.658636, 0.517649},
      {0.208030, 0.718701, 0.472873}, {0.327796, 0.773980, 0.406640},
      {0.477504, 0.821444, 0.318195}, {0.647257, 0.858400, 0.209861},
      {0.824940, 0.884720, 0.106217}, {0.993248, 0.906157, 0.143936},
  }};
  if (!(t > 0.0)) t = 0.0;  // also catches NaN
  t = std::min(t, 1.0);
  const double s = t * (stops.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(s), stops.size() - 2);
  const double f = s - static_cast<double>(i);
  const auto& a = stops[i];
  const auto& b = stops[i + 1];
  return {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]), 1.0};
}

}  // namespace dem::plot
