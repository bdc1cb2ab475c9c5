# Kills at moments spread over a tiny sweep and a tiny calibration, then resumes; a direct shear
# run stopped and resumed from its checkpoint (issue 15).
dem_add_test_suite(reliability_integration_tests LABEL integration
  SOURCES kill_test.cpp checkpoint_test.cpp
  LIBS dem_store)
add_dependencies(reliability_integration_tests study calibrate)
target_compile_definitions(reliability_integration_tests PRIVATE DEM_STUDY_EXE="$<TARGET_FILE:study>"
  DEM_CALIBRATE_EXE="$<TARGET_FILE:calibrate>")
