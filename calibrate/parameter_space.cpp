#include "calibrate/parameter_space.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "common/format.hpp"

namespace dem::calibrate {

double snap12(double v) {
  if (!std::isfinite(v) || v == 0) return v;
  return std::strtod(format_number(v, 12).c_str(), nullptr);
}

ParameterSpace::ParameterSpace(std::vector<FreeParameter> free, lab::MicroParams base)
    : free_(std::move(free)), base_(base) {
  for (const auto& f : free_) {
    if (!(f.min < f.max)) throw std::invalid_argument("ParameterSpace: " + f.name + " has min >= max");
    if (f.scale == Scale::log && !(f.min > 0))
      throw std::invalid_argument("ParameterSpace: " + f.name + " is log-scaled with a non-positive min");
  }
}

double ParameterSpace::to_value(int i, double u) const {
  const FreeParameter& f = free_.at(static_cast<std::size_t>(i));
  u = std::clamp(u, 0.0, 1.0);
  double v;
  if (f.scale == Scale::log) {
    const double a = std::log10(f.min), b = std::log10(f.max);
    v = std::pow(10.0, a + u * (b - a));
  } else {
    v = f.min + u * (f.max - f.min);
  }
  return std::clamp(snap12(v), f.min, f.max);
}

double ParameterSpace::to_unit(int i, double value) const {
  const FreeParameter& f = free_.at(static_cast<std::size_t>(i));
  if (f.scale == Scale::log) {
    const double a = std::log10(f.min), b = std::log10(f.max);
    return (std::log10(value) - a) / (b - a);
  }
  return (value - f.min) / (f.max - f.min);
}

lab::MicroParams ParameterSpace::to_params(const std::vector<double>& u) const {
  if (u.size() != free_.size())
    throw std::invalid_argument("ParameterSpace::to_params: " + std::to_string(u.size()) + " coordinates for " +
                                std::to_string(free_.size()) + " free parameters");
  lab::MicroParams p = base_;
  for (int i = 0; i < dimension(); ++i) lab::set_param(p, free_[static_cast<std::size_t>(i)].name, to_value(i, u[i]));
  return p;
}

std::vector<double> ParameterSpace::to_unit(const lab::MicroParams& p) const {
  std::vector<double> u;
  for (int i = 0; i < dimension(); ++i) u.push_back(to_unit(i, lab::get_param(p, free_[static_cast<std::size_t>(i)].name)));
  return u;
}

std::vector<double> ParameterSpace::values(const lab::MicroParams& p) const {
  std::vector<double> v;
  for (const auto& f : free_) v.push_back(lab::get_param(p, f.name));
  return v;
}

std::vector<double> ParameterSpace::start() const {
  std::vector<double> u;
  for (int i = 0; i < dimension(); ++i) u.push_back(std::clamp(to_unit(i, free_[static_cast<std::size_t>(i)].start), 0.0, 1.0));
  return u;
}

double ParameterSpace::clip(int i, double value) const {
  const FreeParameter& f = free_.at(static_cast<std::size_t>(i));
  return std::clamp(value, f.min, f.max);
}

int ParameterSpace::index(const std::string& name) const {
  for (int i = 0; i < dimension(); ++i)
    if (free_[static_cast<std::size_t>(i)].name == name) return i;
  return -1;
}

}  // namespace dem::calibrate
