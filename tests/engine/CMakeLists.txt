dem_add_test_suite(engine_unit_tests LABEL unit
  SOURCES neighbour_search_test.cpp thread_split_test.cpp
  LIBS dem_engine)
dem_add_test_suite(engine_verification_tests LABEL verification
  SOURCES lammps_scene_a_test.cpp two_disk_collision_test.cpp energy_balance_test.cpp wall_contact_test.cpp integration_stability_test.cpp conservation_test.cpp determinism_test.cpp
  LIBS dem_engine)
dem_add_test_suite(engine_bond_law_tests LABEL unit
  SOURCES bond_law_test.cpp
  LIBS dem_engine)
dem_add_test_suite(engine_model_version_tests LABEL unit
  SOURCES model_version_test.cpp
  LIBS dem_engine)
dem_add_test_suite(engine_bonded_pair_tests LABEL verification
  SOURCES bonded_pair_test.cpp
  LIBS dem_engine)
dem_add_test_suite(engine_checkpoint_tests LABEL unit
  SOURCES checkpoint_test.cpp
  LIBS dem_engine)
# The hot loops are vectorised in the built library (an optimised GCC build only: objdump).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_BUILD_TYPE STREQUAL "Release")
  set(name "verification: the pair loops of both contact laws and the advance of the fused step are vectorised")
  add_test(NAME ${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_vectorised.sh $<TARGET_FILE:dem_engine>)
  set_tests_properties(${name} PROPERTIES LABELS verification)
endif()
