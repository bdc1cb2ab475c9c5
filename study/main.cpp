// `study`: runs sweeps of the lab tests (the weathering study of the echelon-joint direct shear
// test by default) and queries their results (docs/study.md). SIGINT, SIGTERM and SIGHUP stop
// claiming new runs and stop the running ones at their next progress point, recording them as
// interrupted (exit 130, 143, 129); a second signal exits at once.
#include <sys/ioctl.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "cluster/mpi_transport.hpp"
#include "common/stop_signals.hpp"
#include "study/cli.hpp"
#include "study/real_runner.hpp"

int main(int argc, char** argv) {
  dem::install_stop_handlers("study");
  // Under mpirun: rank 0 runs the command, the other ranks serve the runs it hands out
  // (docs/cluster.md); they print nothing, rank 0 reports for the job.
  std::unique_ptr<dem::cluster::Transport> cluster;
  try {
    cluster = dem::cluster::join_mpi_job(&argc, &argv);
  } catch (const std::exception& e) {
    std::cerr << "study: " << e.what() << "\n";
    return 2;
  }
  std::ostream silent(nullptr);  // discards everything
  const bool serving = cluster && cluster->rank() > 0;
  dem::study::CliContext context;
  context.cluster = cluster.get();
  context.backend = dem::study::engine_backend();
  context.out = serving ? static_cast<std::ostream*>(&silent) : &std::cout;
  context.err = serving ? static_cast<std::ostream*>(&silent) : &std::cerr;
  context.stop = &dem::stop_requested();
  const bool terminal = ::isatty(STDERR_FILENO) == 1;
  context.progress = dem::study::default_progress_mode(terminal, std::getenv("TERM"));
  if (winsize w{}; terminal && ::ioctl(STDERR_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 0) context.columns = w.ws_col;
  const int rc = dem::study::run_cli(std::vector<std::string>(argv + 1, argv + argc), context);
  return rc == 130 && dem::stop_signal() ? dem::stop_exit_code() : rc;
}
