#pragma once
// Ranks as threads of one process, for tests of the coordinator and the serving ranks without
// MPI: one mailbox per rank, messages kept in the order they were sent.
#include <deque>
#include <memory>
#include <mutex>
#include <vector>

#include "cluster/transport.hpp"

namespace dem::cluster {

class LoopbackJob {
 public:
  explicit LoopbackJob(int size);
  int size() const { return static_cast<int>(boxes_.size()); }
  // The transport of one rank (valid while the job lives).
  Transport& rank(int r);

 private:
  struct Box {
    std::mutex mutex;
    std::deque<Message> messages;
  };
  class Endpoint;
  std::vector<std::unique_ptr<Box>> boxes_;
  std::vector<std::unique_ptr<Transport>> endpoints_;
  friend class Endpoint;
};

}  // namespace dem::cluster
