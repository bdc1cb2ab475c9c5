# Every dependency comes from a Debian package (see scripts/lib/setup.sh for the list).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
if(DEM_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(Catch)
endif()

# Optional: OpenMPI (libopenmpi-dev, openmpi-bin) for campaigns and calibrations over several
# ranks (cluster/). Without it everything builds and runs as one process.
option(DEM_WITH_MPI "Build the MPI cluster transport when MPI is found" ON)
set(DEM_HAVE_MPI OFF)
if(DEM_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only; no deprecated C++ bindings
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(DEM_HAVE_MPI ON)
  else()
    message(STATUS "MPI not found: the cluster transport is left out (install libopenmpi-dev to have it)")
  endif()
endif()
