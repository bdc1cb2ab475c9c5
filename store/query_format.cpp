#include "store/query_format.hpp"

#include <cmath>
#include <set>

namespace dem::store {

namespace {

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string csv_cell(const nlohmann::json& cell) {
  if (cell.is_null()) return {};
  if (cell.is_string()) return csv_field(cell.get_ref<const std::string&>());
  if (cell.is_number_float()) {
    const double v = cell.get<double>();
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  }
  if (cell.is_boolean()) return cell.get<bool>() ? "1" : "0";
  return csv_field(cell.dump());  // numbers; arrays and objects as JSON text
}

std::vector<std::string> unique_keys(const std::vector<std::string>& columns) {
  std::vector<std::string> keys;
  std::set<std::string> used;
  for (const std::string& name : columns) {
    std::string key = name;
    for (int n = 2; used.count(key); ++n) key = name + "_" + std::to_string(n);
    used.insert(key);
    keys.push_back(key);
  }
  return keys;
}

}  // namespace

std::string format_csv(const QueryResult& result) {
  std::string out;
  for (std::size_t c = 0; c < result.columns.size(); ++c) {
    if (c) out += ',';
    out += csv_field(result.columns[c]);
  }
  out += '\n';
  for (const auto& row : result.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c) out += ',';
      out += csv_cell(row[c]);
    }
    out += '\n';
  }
  return out;
}

std::string format_json(const QueryResult& result) {
  std::vector<std::string> keys;
  for (const std::string& key : unique_keys(result.columns))
    keys.push_back(nlohmann::json(key).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  std::string out = "[";
  for (std::size_t r = 0; r < result.rows.size(); ++r) {
    const auto& row = result.rows[r];
    out += r ? ",\n{" : "\n{";
    for (std::size_t c = 0; c < keys.size(); ++c) {
      if (c) out += ',';
      out += keys[c];
      out += ':';
      // dump() escapes strings as UTF-8 JSON and writes non-finite reals as null.
      out += c < row.size() ? row[c].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) : "null";
    }
    out += '}';
  }
  out += result.rows.empty() ? "]\n" : "\n]\n";
  return out;
}

}  // namespace dem::store
