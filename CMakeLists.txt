# Cemented soft-rock DEM workflow: engine, virtual lab, calibration and weathering study.
cmake_minimum_required(VERSION 3.22)
project(echelon_dem VERSION 0.2.0 LANGUAGES CXX)

# Users build where they run: tune for the host CPU unless a portable package is wanted.
option(PORTABLE "Build for x86-64-v2 instead of the host CPU" OFF)
option(DEM_BUILD_TESTS "Build the Catch2 test suite" ON)
option(DEM_FUZZ "Build the libFuzzer targets (clang; the fuzz preset)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(cmake/CompilerFlags.cmake)
include(cmake/Dependencies.cmake)

include(cmake/CodeIdentity.cmake)

# Layers, bottom up: common; engine (core, lab, fields), plot, store; converge, calibrate, study;
# the dem application.
add_subdirectory(common)
add_subdirectory(plot)
add_subdirectory(engine)
add_subdirectory(store)
add_subdirectory(runs)
add_subdirectory(cluster)
add_subdirectory(converge)
add_subdirectory(calibrate)
add_subdirectory(study)
add_subdirectory(dem)
add_subdirectory(fuzz)

if(DEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
