dem_add_test_suite(scene_unit_tests LABEL unit
  SOURCES engine_scene_test.cpp
  LIBS dem_scene)

# The dem command line, run as a process.
dem_add_test_suite(dem_cli_tests LABEL unit
  SOURCES dem_cli_test.cpp
  LIBS dem_engine)
add_dependencies(dem_cli_tests dem)
target_compile_definitions(dem_cli_tests PRIVATE DEM_EXE="$<TARGET_FILE:dem>")

# dem lab's snapshots of a small direct shear test, run as a process (a few seconds).
dem_add_test_suite(dem_snapshot_tests LABEL verification
  SOURCES dem_lab_snapshots_test.cpp
  LIBS dem_engine)
add_dependencies(dem_snapshot_tests dem)
target_compile_definitions(dem_snapshot_tests PRIVATE DEM_EXE="$<TARGET_FILE:dem>")
