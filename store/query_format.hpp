#pragma once
// The result of a read-only SQL query, and its rendering as CSV or JSON (`study query`).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dem::store {

// Column names in statement order; each cell is a number (integer or real), a string or null.
struct QueryResult {
  std::vector<std::string> columns;
  std::vector<std::vector<nlohmann::json>> rows;
};

// Header line, then one line per row, lines ended by '\n'. RFC 4180 quoting: a field holding a
// comma, a double quote, CR or LF is enclosed in double quotes, with inner quotes doubled.
// Null is an empty field; reals are written in shortest round-trip form; inf/nan as inf, -inf, nan.
std::string format_csv(const QueryResult& result);

// A JSON array with one object per row, keys in column order; null stays null and so does a
// non-finite real. Repeated column names get a suffix (_2, _3, ...) to keep the keys unique.
// One row per line, so the output is both valid JSON and easy to diff.
std::string format_json(const QueryResult& result);

}  // namespace dem::store
