# Catch2 suites, one executable per module and label, registered test by test with CTest.
# Labels: unit (seconds), verification (physics against formulas and LAMMPS), integration.
add_library(dem_catch_main OBJECT catch_main.cpp)
target_link_libraries(dem_catch_main PUBLIC Catch2::Catch2)

set(DEM_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

function(dem_add_test_suite name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:dem_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 dem_flags ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  target_compile_definitions(${name} PRIVATE DEM_TEST_DATA="${DEM_TEST_DATA}"
                                             DEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # ctest runs tests side by side (--parallel nproc): each gets one OpenMP thread unless it asks
  # for more (the determinism tests do), so that tests never oversubscribe the cores (spin-waiting
  # threads made them 10x slower; scripts/test also sets OMP_WAIT_POLICY=passive).
  catch_discover_tests(${name} TEST_PREFIX "${T_LABEL}: "
    PROPERTIES LABELS ${T_LABEL} ENVIRONMENT OMP_NUM_THREADS=1)
endfunction()

foreach(module engine lab store plot calibrate study converge scene corpus cluster reliability fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

add_subdirectory(fields)
