#pragma once
// Files the tools ship with (campaigns/, the converged settings, the benchmark scenes) are found
// from the source tree the binaries were built from, wherever they run. Outputs (results/) go
// where the user says, by default below the working directory.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace dem {

// <source tree>/relative.
std::filesystem::path project_path(std::string_view relative);

// Where `dem lab`, `dem converge` and `calibrate` keep generated packings unless told otherwise
// (`study` keeps them beside its database). A cache changes no result, only the time to get one.
inline constexpr std::string_view kSampleCache = "results/sample-cache";

// A file the command is about to write, named by `field` as the user wrote it (--output).
struct NamedPath {
  std::string field, path;
};
// Throws InputError before any work when writing `output` would destroy an input (the same file
// as one of `inputs`, through any spelling or link), or could not succeed (a directory; a parent
// that is a file; a folder that cannot be written). A missing parent folder is fine: writers
// create it.
void check_output_path(const NamedPath& output, const std::vector<NamedPath>& inputs);

}  // namespace dem
