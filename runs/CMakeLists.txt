# Lab runs as database records, shared by converge, calibrate and study.
add_library(dem_runs STATIC lab_record.cpp checkpoint_file.cpp)
target_include_directories(dem_runs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem_runs PUBLIC dem_engine dem_store dem_flags)
