#pragma once
// The cluster transport over MPI (OpenMPI from Debian), built when CMake finds MPI
// (DEM_WITH_MPI, on by default). A process started by mpirun joins the job; any other process
// runs alone, without touching MPI, exactly as a build without MPI does.
#include <memory>

#include "cluster/transport.hpp"

namespace dem::cluster {

// True when this build has MPI.
bool built_with_mpi();

// The job of this process when an MPI launcher started it (MPI_Init_thread with
// MPI_THREAD_SERIALIZED; MPI_Finalize when the transport is destroyed), nullptr otherwise.
// Throws when launched under MPI by a build without it, so that K copies never each run the
// whole campaign.
std::unique_ptr<Transport> join_mpi_job(int* argc, char*** argv);

}  // namespace dem::cluster
