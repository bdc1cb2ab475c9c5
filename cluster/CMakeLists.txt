# Runs past one process: rank 0 coordinates (and alone touches the database), the other ranks
# compute (issue 16). The transport is MPI when the build has it (DEM_WITH_MPI), an in-process
# loopback in the tests.
add_library(dem_cluster STATIC
  protocol.cpp
  coordinator.cpp
  server.cpp
  loopback_transport.cpp
  mpi_transport.cpp
)
target_include_directories(dem_cluster PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem_cluster PUBLIC dem_flags dem_common dem_store nlohmann_json::nlohmann_json)
if(DEM_HAVE_MPI)
  target_link_libraries(dem_cluster PRIVATE MPI::MPI_CXX)
  target_compile_definitions(dem_cluster PRIVATE DEM_HAVE_MPI=1)
endif()
