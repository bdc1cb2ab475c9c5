#pragma once
// The standard stability scenes by name, built once per test executable.
#include <stdexcept>
#include <string>
#include <vector>

#include "converge/stability.hpp"

namespace converge_test {
inline const dem::converge::StabilityScene& scene(const std::string& name) {
  static const std::vector<dem::converge::StabilityScene> all = dem::converge::standard_scenes();
  for (const auto& s : all)
    if (s.name == name) return s;
  throw std::runtime_error("no scene " + name);
}
}  // namespace converge_test
