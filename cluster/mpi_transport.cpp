#include "cluster/mpi_transport.hpp"

#include <cstdlib>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#ifdef DEM_HAVE_MPI
#include <mpi.h>
#endif

namespace dem::cluster {

namespace {

// Set by the launchers: OpenMPI's mpirun, PMI/PMIx (srun, MPICH's hydra).
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

#ifdef DEM_HAVE_MPI
void check(int rc, const char* call) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int n = 0;
  MPI_Error_string(rc, text, &n);
  throw std::runtime_error(std::string("MPI: ") + call + " failed: " + std::string(text, static_cast<std::size_t>(n)));
}

class MpiTransport final : public Transport {
 public:
  MpiTransport(int* argc, char*** argv) {
    int provided = 0;
    check(MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided), "MPI_Init_thread");
    if (provided < MPI_THREAD_SERIALIZED) {
      MPI_Finalize();
      throw std::runtime_error("MPI: this MPI library gives no MPI_THREAD_SERIALIZED support, which rank 0's workers need");
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    MPI_Comm node;
    check(MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node), "MPI_Comm_split_type");
    MPI_Comm_size(node, &node_ranks_);
    MPI_Comm_free(&node);
  }
  ~MpiTransport() override { MPI_Finalize(); }

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  int ranks_on_node() const override { return node_ranks_; }

  void send(int to, int tag, std::string_view bytes) override {
    if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::runtime_error("MPI: a message of " + std::to_string(bytes.size()) + " bytes is larger than MPI_Send takes");
    check(MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD), "MPI_Send");
  }

  std::optional<Message> poll(int from) override {
    int flag = 0;
    MPI_Status status;
    check(MPI_Iprobe(from < 0 ? MPI_ANY_SOURCE : from, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status), "MPI_Iprobe");
    if (!flag) return std::nullopt;
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    Message m;
    m.source = status.MPI_SOURCE;
    m.tag = status.MPI_TAG;
    m.bytes.resize(static_cast<std::size_t>(count));
    check(MPI_Recv(m.bytes.data(), count, MPI_BYTE, m.source, m.tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
    return m;
  }

 private:
  int rank_ = 0, size_ = 1, node_ranks_ = 1;
};
#endif

}  // namespace

bool built_with_mpi() {
#ifdef DEM_HAVE_MPI
  return true;
#else
  return false;
#endif
}

std::unique_ptr<Transport> join_mpi_job(int* argc, char*** argv) {
  if (!launched_by_mpi()) return nullptr;
#ifdef DEM_HAVE_MPI
  return std::make_unique<MpiTransport>(argc, argv);
#else
  (void)argc;
  (void)argv;
  throw std::runtime_error(
      "started by an MPI launcher, but this build has no MPI: install libopenmpi-dev and rebuild "
      "(cmake -DDEM_WITH_MPI=ON), or run without mpirun");
#endif
}

}  // namespace dem::cluster
