#pragma once
// The `study` command line as a function, so that tests drive it with a synthetic runner and
// their own streams. Exit codes: 0 success; 1 a run failed or a command failed (database
// error, no data); 2 bad input (unknown field, out-of-range value, bad option), with nothing
// written to the database; 130 a sweep interrupted by SIGINT.
#include <atomic>
#include <iosfwd>
#include <string>
#include <vector>

#include "engine/core/model_version.hpp"
#include "cluster/transport.hpp"
#include "study/sweep.hpp"

namespace dem::study {

struct CliContext {
  LabBackend backend;                // backend.run empty: `study sweep` refuses (no runner in this build)
  std::ostream* out = nullptr;       // stdout
  std::ostream* err = nullptr;       // stderr: progress, notices, errors
  const std::atomic<bool>* stop = nullptr;  // set by SIGINT
  int cores = 0;                     // 0: all cores of the machine
  ProgressMode progress = ProgressMode::plain;  // sweep progress without --progress (main: live on a terminal)
  int columns = 100;                 // the terminal's width, for live progress lines
  std::string code_version = results_version();  // what run keys hold (model version and build)
  cluster::Transport* cluster = nullptr;  // the MPI job this process is a rank of (nullptr: alone)
};

// args: the arguments after the program name, e.g. {"sweep", "alpha=0,5", "--db", "x.sqlite"}.
int run_cli(const std::vector<std::string>& args, const CliContext& context);

}  // namespace dem::study
