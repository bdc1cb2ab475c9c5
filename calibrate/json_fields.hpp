#pragma once
// Strict reading of one JSON object: every key must be one of the allowed ones, every value of
// the expected type, and each error message starts with the field's JSON path
// ("targets.E.tolerance: ...") and says what is allowed.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dem::calibrate::detail {

// "a.b" + "c" -> "a.b.c"; "" + "c" -> "c".
std::string join_path(const std::string& parent, const std::string& key);
// The value as it appears in a message: numbers with %.6g, strings quoted, others dumped.
std::string show(const nlohmann::json& value);
std::string show(double value);

[[noreturn]] void fail(const std::string& path, const std::string& what);

class ObjectReader {
 public:
  // Throws unless j is an object whose keys are all in `allowed`.
  ObjectReader(const nlohmann::json& j, std::string path, std::vector<std::string> allowed);

  const std::string& path() const { return path_; }
  std::string path(const std::string& key) const { return join_path(path_, key); }
  bool has(const std::string& key) const { return j_.contains(key); }
  const nlohmann::json& at(const std::string& key) const { return j_.at(key); }

  // Typed reads; the fallback is returned when the key is absent.
  double number(const std::string& key, double fallback) const;
  double required_number(const std::string& key) const;
  std::int64_t integer(const std::string& key, std::int64_t fallback) const;
  std::string string(const std::string& key, const std::string& fallback) const;

 private:
  double as_number(const std::string& key) const;
  const nlohmann::json& j_;
  std::string path_;
};

// Range checks: throw "<path>: must be <rule> (got <value>)".
void require(bool ok, const std::string& path, const std::string& rule, double value);

}  // namespace dem::calibrate::detail
