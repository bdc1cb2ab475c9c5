dem_add_test_suite(fields_unit_tests LABEL unit
  SOURCES particle_stress_test.cpp vtk_writer_test.cpp snapshot_pictures_test.cpp pvd_collection_test.cpp
  LIBS dem_fields)
