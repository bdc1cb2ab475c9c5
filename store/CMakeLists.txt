# The results database (SQLite), shared by `calibrate` and `study`: campaigns, runs with their
# outcomes, series, failure events and artifacts, and calibration evaluations.
# Users include it as "store/results_db.hpp".
add_library(dem_store STATIC
  sqlite_handle.cpp
  schema.cpp
  query_format.cpp
  results_db.cpp
  run_queue.cpp
  run_result_codec.cpp
  shard_merge.cpp
)
target_include_directories(dem_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem_store PUBLIC dem_common dem_flags SQLite::SQLite3 nlohmann_json::nlohmann_json)
