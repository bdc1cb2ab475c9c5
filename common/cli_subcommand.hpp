#pragma once
// A mistyped command (`study sweeep`, `dem runn`) named as the user wrote it, with the commands
// there are: CLI11 alone would say only "A subcommand is required".
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace dem {

// The message for `first` (the first command-line word) when it is neither an option nor one
// of app's subcommands; nothing otherwise.
inline std::optional<std::string> unknown_subcommand(const CLI::App& app, const std::string& first) {
  if (first.empty() || first[0] == '-') return std::nullopt;
  std::string names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == first) return std::nullopt;
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  return "unknown command '" + first + "': one of " + names;
}

}  // namespace dem
