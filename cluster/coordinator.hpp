#pragma once
// Rank 0 of a cluster job: hands runs out to the ranks that compute, one run per rank at a
// time, as they become free (runs take very different times), and computes one itself when no
// other rank is free. Called from the run queue's workers (store/run_queue.hpp), one call per
// claimed run, so every claim, heartbeat and result stays in this process: the database never
// leaves rank 0.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <vector>

#include <nlohmann/json.hpp>

#include "cluster/protocol.hpp"
#include "cluster/transport.hpp"
#include "store/results_db.hpp"

namespace dem::cluster {

struct CoordinatorOptions {
  bool compute_locally = true;              // rank 0 runs one run itself when every other rank is busy
  std::filesystem::path file_root;          // where files sent by the ranks go (their paths are relative to it)
  const std::atomic<bool>* stop = nullptr;  // set: running remote runs are cancelled
  double poll_interval_s = 0.002;           // how often a waiting worker looks for its rank's messages
};

// What the coordination cost, for the throughput figures (docs/cluster.md).
struct CoordinatorStats {
  std::int64_t remote_runs = 0, local_runs = 0;
  std::int64_t messages_sent = 0, messages_received = 0;
  std::int64_t bytes_sent = 0, bytes_received = 0;
};

class Coordinator {
 public:
  // transport: rank 0 of a job of at least one rank.
  Coordinator(Transport& transport, CoordinatorOptions options = {});
  ~Coordinator();  // finish()
  Coordinator(const Coordinator&) = delete;
  Coordinator& operator=(const Coordinator&) = delete;

  // How many runs can go at once: the other ranks, plus rank 0 when it computes.
  int slots() const;

  // Runs one job on a free rank, or with `local` on rank 0 when only its slot is free; blocks
  // until it is done. A rank's failure is rethrown as std::runtime_error, its interruption as
  // store::RunInterrupted, so the run queue records them as it would a local run.
  store::RunResult run(const nlohmann::json& work, const std::function<store::RunResult()>& local,
                       const std::function<void(const Progress&)>& progress = {});

  // Tells every rank there is no more work (they return from serve()). Idempotent.
  void finish();

  CoordinatorStats stats() const;

 private:
  int acquire_slot();
  void release_slot(int slot);
  store::RunResult wait_for(int rank, const std::function<void(const Progress&)>& progress);
  void write_file(std::string_view bytes) const;

  Transport& transport_;
  CoordinatorOptions options_;
  mutable std::mutex comm_mutex_;  // every call into the transport
  std::mutex slot_mutex_;
  std::vector<bool> busy_;  // by rank; rank 0 is the local slot
  bool finished_ = false;
  CoordinatorStats stats_;
};

}  // namespace dem::cluster
