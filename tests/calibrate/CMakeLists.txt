dem_add_test_suite(calibrate_unit_tests LABEL unit
  SOURCES
    spec_test.cpp
    parameter_space_test.cpp
    objective_test.cpp
    evaluator_test.cpp
    optimiser_test.cpp
    report_test.cpp
    cli_test.cpp
  LIBS dem_calibrate dem_store)
# The command-line tests run the real executable (with --model fake).
add_dependencies(calibrate_unit_tests calibrate)
target_compile_definitions(calibrate_unit_tests PRIVATE DEM_CALIBRATE_EXE="$<TARGET_FILE:calibrate>")
