dem_add_test_suite(store_unit_tests LABEL unit
  SOURCES
    schema_test.cpp
    runs_test.cpp
    summary_views_test.cpp
    evaluations_test.cpp
    query_test.cpp
    access_test.cpp
    format_test.cpp
    foreign_and_read_only_test.cpp
  LIBS dem_store)
