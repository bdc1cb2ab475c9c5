// `study`: runs the weathering sweep of the echelon-joint direct shear test and queries its
// results (docs/study.md). Ctrl-C stops claiming new runs and stops the running ones at their
// next progress point, recording them as interrupted; a second Ctrl-C exits at once.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <string>
#include <vector>

#include "study/cli.hpp"
#include "study/real_runner.hpp"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the SIGINT flag must be lock-free");

extern "C" void on_sigint(int) {
  if (g_stop.exchange(true)) {
    std::signal(SIGINT, SIG_DFL);
    std::raise(SIGINT);
    return;
  }
  static const char msg[] =
      "\nstudy: interrupt: no new runs; running runs stop at their next progress point (Ctrl-C again: exit now)\n";
  [[maybe_unused]] const auto n = write(STDERR_FILENO, msg, sizeof msg - 1);
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, on_sigint);
  dem::study::CliContext context;
  context.backend = dem::study::engine_backend();
  context.out = &std::cout;
  context.err = &std::cerr;
  context.stop = &g_stop;
  return dem::study::run_cli(std::vector<std::string>(argv + 1, argv + argc), context);
}
