#include "common/paths.hpp"

#include <unistd.h>

#include "common/errors.hpp"

namespace dem {

std::filesystem::path project_path(std::string_view relative) {
  return std::filesystem::path(DEM_SOURCE_DIR) / std::filesystem::path(relative);
}

void check_output_path(const NamedPath& output, const std::vector<NamedPath>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path out(output.path);
  const std::string where = output.field + " " + output.path;
  if (output.path.empty()) throw InputError(output.field + ": empty path");
  if (fs::is_directory(out, ec)) throw InputError(where + " is a directory: give a file name");
  for (const NamedPath& in : inputs) {
    if (in.path.empty()) continue;
    if (fs::exists(out, ec) && fs::exists(in.path, ec) && fs::equivalent(out, in.path, ec))
      throw InputError(where + " is the same file as " + in.field + " " + in.path + ": writing it would destroy it");
  }
  // The nearest existing ancestor must be a writable folder.
  fs::path parent = fs::absolute(out, ec).parent_path();
  while (!parent.empty() && !fs::exists(parent, ec) && parent != parent.parent_path()) parent = parent.parent_path();
  if (!fs::is_directory(parent, ec))
    throw InputError(where + ": " + parent.string() + " is a file, not a folder");
  if (::access(parent.c_str(), W_OK) != 0) throw InputError(where + ": folder " + parent.string() + " is not writable");
}

}  // namespace dem
