dem_add_test_suite(plot_unit_tests LABEL unit
  SOURCES color_test.cpp axis_test.cpp chart_test.cpp field_picture_test.cpp montage_test.cpp
  LIBS dem_plot)
