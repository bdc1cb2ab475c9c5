#include "common/format.hpp"

#include <cmath>
#include <cstdio>

#include <fmt/format.h>

namespace dem {

std::string format_number(double v, int significant) { return fmt::format("{:.{}g}", v, significant); }

std::string format_quantity(double v, const std::string& unit, int significant) {
  if (unit == "Pa") {
    const double a = std::fabs(v);
    if (a >= 1e9) return format_number(v / 1e9, significant) + " GPa";
    if (a >= 1e6) return format_number(v / 1e6, significant) + " MPa";
    if (a >= 1e3) return format_number(v / 1e3, significant) + " kPa";
    return format_number(v, significant) + " Pa";
  }
  if (unit == "m") {
    const double a = std::fabs(v);
    if (a > 0 && a < 1e-3) return format_number(v * 1e6, significant) + " um";
    if (a > 0 && a < 1) return format_number(v * 1e3, significant) + " mm";
    return format_number(v, significant) + " m";
  }
  if (unit.empty() || unit == "-") return format_number(v, significant);
  return format_number(v, significant) + " " + unit;
}

std::string format_percent(double fraction, int decimals) {
  return fmt::format("{:+.{}f}%", 100.0 * fraction, decimals);
}

std::string format_share(double fraction, int decimals) {
  return fmt::format("{:.{}f}%", 100.0 * fraction, decimals);
}

std::string format_printf(const char* conversion, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, conversion, v);
  return buffer;
}

std::string pad_cell(const std::string& s, std::size_t width) {
  return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' ');
}

}  // namespace dem
