#pragma once
// Files the tools ship with (campaigns/, the converged settings, the benchmark scenes) are found
// from the source tree the binaries were built from, wherever they run. Outputs (results/) go
// where the user says, by default below the working directory.
#include <filesystem>
#include <string_view>

namespace dem {

// <source tree>/relative.
std::filesystem::path project_path(std::string_view relative);

// Where `dem lab`, `dem converge` and `calibrate` keep generated packings unless told otherwise
// (`study` keeps them beside its database). A cache changes no result, only the time to get one.
inline constexpr std::string_view kSampleCache = "results/sample-cache";

}  // namespace dem
