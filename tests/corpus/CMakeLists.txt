# The bad-input corpus, run through the three executables.
dem_add_test_suite(corpus_integration_tests LABEL integration
  SOURCES bad_inputs_test.cpp
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(corpus_integration_tests dem study calibrate)
target_compile_definitions(corpus_integration_tests PRIVATE DEM_EXE="$<TARGET_FILE:dem>"
  DEM_STUDY_EXE="$<TARGET_FILE:study>" DEM_CALIBRATE_EXE="$<TARGET_FILE:calibrate>")
