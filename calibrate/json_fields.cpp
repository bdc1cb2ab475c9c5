#include "calibrate/json_fields.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/errors.hpp"

namespace dem::calibrate::detail {

std::string join_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string show(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

std::string show(const nlohmann::json& value) {
  if (value.is_number()) return show(value.get<double>());
  return value.dump();
}

void fail(const std::string& path, const std::string& what) {
  throw InputError((path.empty() ? std::string("spec") : path) + ": " + what);
}

ObjectReader::ObjectReader(const nlohmann::json& j, std::string path, std::vector<std::string> allowed)
    : j_(j), path_(std::move(path)) {
  if (!j_.is_object()) fail(path_, "expected a JSON object (got " + show(j_) + ")");
  for (const auto& [key, value] : j_.items()) {
    bool known = false;
    for (const auto& a : allowed) known = known || a == key;
    if (known) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail(join_path(path_, key), "unknown field (allowed here: " + list + ")");
  }
}

double ObjectReader::as_number(const std::string& key) const {
  const auto& v = j_.at(key);
  if (!v.is_number()) fail(path(key), "expected a number (got " + show(v) + ")");
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(path(key), "expected a finite number");
  return d;
}

double ObjectReader::number(const std::string& key, double fallback) const {
  return has(key) ? as_number(key) : fallback;
}

double ObjectReader::required_number(const std::string& key) const {
  if (!has(key)) fail(path(key), "missing (a number is required)");
  return as_number(key);
}

std::int64_t ObjectReader::integer(const std::string& key, std::int64_t fallback) const {
  if (!has(key)) return fallback;
  const auto& v = j_.at(key);
  if (v.is_number_integer()) return v.get<std::int64_t>();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9.0e15) return static_cast<std::int64_t>(d);
  }
  fail(path(key), "expected an integer (got " + show(v) + ")");
}

std::string ObjectReader::string(const std::string& key, const std::string& fallback) const {
  if (!has(key)) return fallback;
  const auto& v = j_.at(key);
  if (!v.is_string()) fail(path(key), "expected a string (got " + show(v) + ")");
  return v.get<std::string>();
}

void require(bool ok, const std::string& path, const std::string& rule, double value) {
  if (!ok) fail(path, "must be " + rule + " (got " + show(value) + ")");
}

}  // namespace dem::calibrate::detail
