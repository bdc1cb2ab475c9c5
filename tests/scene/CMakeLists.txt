dem_add_test_suite(scene_unit_tests LABEL unit
  SOURCES engine_scene_test.cpp
  LIBS dem_scene)
