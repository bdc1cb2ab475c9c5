# Fuzz targets (issue 15): the campaign, targets and scene parsers, the sweep arguments and the
# query guard. With DEM_FUZZ (cmake --preset fuzz: clang, libFuzzer, ASan + UBSan) each is a
# libFuzzer executable; in every build the corpus replay test (tests/fuzz) runs them on the
# committed corpus (fuzz/corpus/<target>/).
set(DEM_FUZZ_TARGETS campaign targets scene sweep_args query_guard)
set(DEM_FUZZ_TARGETS ${DEM_FUZZ_TARGETS} PARENT_SCOPE)

add_library(dem_fuzz_targets STATIC
  campaign_fuzzer.cpp targets_fuzzer.cpp scene_fuzzer.cpp sweep_args_fuzzer.cpp query_guard_fuzzer.cpp)
target_include_directories(dem_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem_fuzz_targets PUBLIC dem_flags dem_study dem_calibrate dem_scene dem_store)

if(DEM_FUZZ)
  foreach(t ${DEM_FUZZ_TARGETS})
    add_executable(fuzz_${t} ${t}_fuzzer.cpp)
    target_compile_definitions(fuzz_${t} PRIVATE DEM_LIBFUZZER=1)
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${t} PRIVATE dem_flags dem_study dem_calibrate dem_scene dem_store)
  endforeach()
endif()
