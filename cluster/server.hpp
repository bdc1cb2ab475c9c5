#pragma once
// A rank that computes (rank > 0 of a cluster job): waits for work from rank 0, runs it with
// the handler, sends back the result (or why it failed or stopped), until rank 0 says stop.
// It never opens the database.
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cluster/protocol.hpp"
#include "cluster/transport.hpp"
#include "store/results_db.hpp"

namespace dem::cluster {

// What a handler returns: the run's result and the files to send to rank 0 (empty when the
// artifacts are written straight into a folder rank 0 shares).
struct ServedRun {
  store::RunResult result;
  struct File {
    std::filesystem::path source;  // where this rank wrote it (removed once sent)
    std::string relative;          // where it goes, relative to rank 0's artifact root
  };
  std::vector<File> files;
};

// Runs one work item. progress() reports a point to rank 0 (at most once per
// progress_interval_s) and throws store::RunInterrupted once the run is to stop (a signal here,
// or rank 0 cancelled it): call it from the run's progress hook.
using Handler = std::function<ServedRun(const nlohmann::json& work, const std::function<void(const Progress&)>& progress)>;

struct ServeOptions {
  const std::atomic<bool>* stop = nullptr;  // this rank's signal flag
  double progress_interval_s = 2;
  double poll_interval_s = 0.002;
};

// Returns the number of runs served, when rank 0 sends stop.
int serve(Transport& transport, const Handler& handler, const ServeOptions& options = {});

}  // namespace dem::cluster
