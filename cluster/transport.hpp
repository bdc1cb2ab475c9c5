#pragma once
// What the cluster layer needs from a message-passing library: ranks 0..size-1 and tagged byte
// messages between them, received without blocking. MPI provides it across nodes
// (cluster/mpi_transport.hpp); an in-process loopback provides it to the tests. Not
// thread-safe: the coordinator serialises its calls, a serving rank is single-threaded.
#include <optional>
#include <string>
#include <string_view>

namespace dem::cluster {

struct Message {
  int source = -1;
  int tag = 0;
  std::string bytes;
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // How many ranks of the job share this rank's node (its cores).
  virtual int ranks_on_node() const = 0;
  virtual void send(int to, int tag, std::string_view bytes) = 0;
  // The next message from `from` (from any rank when from < 0) if one has arrived.
  virtual std::optional<Message> poll(int from) = 0;
};

}  // namespace dem::cluster
