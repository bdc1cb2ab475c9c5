# The bottom layer every module builds on: errors, number formatting, the stable hash, strict
# JSON reading and the settings schemas. No physics, no SQLite, no Cairo.
add_library(dem_common STATIC
  errors.cpp
  format.cpp
  stable_hash.cpp
  json_file.cpp
  json_object.cpp
  schema.cpp
  statistics.cpp
  paths.cpp
  code_identity.cpp
  stop_signals.cpp
  atomic_file.cpp
)
target_include_directories(dem_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem_common PUBLIC dem_flags fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(dem_common PRIVATE DEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DEM_PROJECT_VERSION="${PROJECT_VERSION}" DEM_BUILD_FLAVOUR="${DEM_BUILD_FLAVOUR}")
target_include_directories(dem_common PRIVATE ${PROJECT_BINARY_DIR})
add_dependencies(dem_common dem_code_revision)
