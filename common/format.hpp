#pragma once
// Numbers as users read them, in messages, tables and reports (libfmt underneath).
#include <string>

namespace dem {

// Shortest form with this many significant digits, as printf's %g: 1e-09, 0.3, 2.16e+06.
std::string format_number(double v, int significant = 6);

// A value with its unit scaled to a readable prefix: 2.16e6 Pa -> "2.16 MPa", 3e8 "N/m" ->
// "3e+08 N/m" (only Pa and m get prefixes), with `significant` digits.
std::string format_quantity(double v, const std::string& unit, int significant = 4);

// Percent with a sign: 0.0213 -> "+2.13%".
std::string format_percent(double fraction, int decimals = 2);

// Percent without a sign: 0.0213 -> "2.13%" (a size: an error, a tolerance, a scatter).
std::string format_share(double fraction, int decimals = 2);

// One number through a printf conversion ("%+.2f", "%.4g"): for fixed-layout tables.
std::string format_printf(const char* conversion, double v);

// s padded with spaces to width (one space after it when it is as wide or wider): a table cell.
std::string pad_cell(const std::string& s, std::size_t width);

}  // namespace dem
