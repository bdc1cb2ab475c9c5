# The cluster layer: the run-result codec and the coordinator with its serving ranks over the
# loopback transport (unit); whole sweeps and calibrations under mpirun against one process,
# and shards merged (integration).
dem_add_test_suite(cluster_unit_tests LABEL unit
  SOURCES codec_test.cpp coordinator_test.cpp
  LIBS dem_cluster)

dem_add_test_suite(cluster_integration_tests LABEL integration
  SOURCES mpi_job_test.cpp
  LIBS dem_store)
add_dependencies(cluster_integration_tests study calibrate)
target_compile_definitions(cluster_integration_tests PRIVATE DEM_STUDY_EXE="$<TARGET_FILE:study>"
  DEM_CALIBRATE_EXE="$<TARGET_FILE:calibrate>")
if(DEM_HAVE_MPI)
  target_compile_definitions(cluster_integration_tests PRIVATE DEM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
