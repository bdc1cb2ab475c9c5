#pragma once
// Runs one of the project's executables as a process, as a user would (the corpus, cluster
// and shard tests): in a folder, behind an optional launcher (mpirun), stdout and stderr
// together.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace dem::testing {

struct CommandResult {
  int code;
  std::string text;  // stdout and stderr
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// launcher: words put before the executable (e.g. "mpirun -np 3"), or "".
inline CommandResult run_command(const std::filesystem::path& dir, const std::string& launcher, const std::string& exe,
                                 const std::vector<std::string>& args) {
  std::ostringstream cmd;
  cmd << "cd '" << dir.string() << "' && " << launcher << " '" << exe << "'";
  for (const auto& a : args) cmd << " '" << a << "'";
  cmd << " >out.txt 2>&1";
  const int status = std::system(cmd.str().c_str());
  CommandResult r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir / "out.txt")};
  std::filesystem::remove(dir / "out.txt");
  return r;
}

}  // namespace dem::testing
