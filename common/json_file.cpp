#include "common/json_file.hpp"

#include "common/atomic_file.hpp"

#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "common/errors.hpp"

namespace dem {

nlohmann::json parse_json_strict(std::string_view text, std::string_view source) {
  using nlohmann::json;
  // One set of keys per open object (arrays push an empty marker so that their values are not
  // taken for keys of the enclosing object).
  std::vector<std::set<std::string>> keys;
  std::vector<std::string> paths;
  std::string duplicate;
  const json::parser_callback_t check = [&](int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: keys.emplace_back(); break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!keys.empty()) keys.pop_back();
        break;
      case json::parse_event_t::key:
        if (!keys.empty() && !keys.back().insert(parsed.get<std::string>()).second && duplicate.empty())
          duplicate = parsed.get<std::string>();
        break;
      case json::parse_event_t::value: break;
    }
    return true;
  };
  json j;
  try {
    j = json::parse(text.begin(), text.end(), check, /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const json::exception& e) {
    // nlohmann's messages start with "[json.exception.parse_error.101] parse error at line 3, ...".
    std::string what = e.what();
    if (const auto close = what.find("] "); what.rfind("[json.exception", 0) == 0 && close != std::string::npos)
      what = what.substr(close + 2);
    throw InputError(std::string(source) + " is not valid JSON: " + what);
  }
  if (!duplicate.empty())
    throw InputError(std::string(source) + ": the key \"" + duplicate +
                     "\" appears twice in one object (each field may be given once)");
  return j;
}

nlohmann::json read_json_file(const std::filesystem::path& path, std::string_view what) {
  const std::string name = std::string(what) + " " + path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(name + " does not exist");
  if (std::filesystem::is_directory(path, ec)) throw InputError(name + " is a directory, not a JSON file");
  const std::optional<std::string> text = read_whole_file(path);
  if (!text) throw InputError(name + " cannot be read (permissions?)");
  return parse_json_strict(*text, name);
}

}  // namespace dem
