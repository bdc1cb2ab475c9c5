#pragma once
// Checks for command-line numbers whose refusal reads as the rest of the project's input errors
// ("must be a positive number, got -5"): CLI11's own PositiveNumber prints its range as
// "0.000000 to 1797...", and its Range "0.000000 to 100.000000".
#include <cmath>
#include <string>

#include <CLI/CLI.hpp>

#include "common/format.hpp"

namespace dem {

inline CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v) || !(v > 0))
          return "must be a positive number, got '" + text + "'";
        return {};
      },
      "POSITIVE");
}

// A number from lo to hi, both included.
inline CLI::Validator number_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v) || !(v >= lo && v <= hi))
          return "must be a number from " + format_number(lo) + " to " + format_number(hi) + ", got '" + text + "'";
        return {};
      },
      format_number(lo) + " to " + format_number(hi));
}

}  // namespace dem
