# The DEM engine: physics kernels (core/), the virtual laboratory (lab/), file I/O (io/),
# and the `dem` command line (cli/).
add_library(dem_engine
  core/errors.cpp
  core/particles.cpp
  core/pair_topology.cpp
  core/neighbour_search.cpp
  core/laws/particle_contact.cpp
  core/laws/bond.cpp
  core/laws/hooke_history.cpp
  core/laws/rock_contact.cpp
  core/wall.cpp
  core/wall_contacts.cpp
  core/integrator.cpp
  core/simulation.cpp
  core/stable_hash.cpp
  core/thread_split.cpp
  lab/micro_params.cpp
  lab/sample.cpp
  lab/rock_scene.cpp
  lab/platen_loading.cpp
  lab/macro_tests.cpp
  lab/echelon_joints.cpp
  lab/direct_shear.cpp
  lab/converged_settings.cpp
  io/particle_file.cpp
  bench/scene_a.cpp
)
target_include_directories(dem_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem_engine PUBLIC dem_flags Eigen3::Eigen OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
target_compile_definitions(dem_engine PUBLIC DEM_CODE_VERSION="${DEM_CODE_VERSION}")

add_executable(dem cli/dem_main.cpp cli/lab_command.cpp cli/converge_command.cpp)
target_link_libraries(dem PRIVATE dem_engine dem_fields dem_converge CLI11::CLI11)
target_link_libraries(dem PRIVATE dem_scene)

# Stress fields, VTK snapshots and snapshot pictures (library dem_fields).
add_subdirectory(fields)
add_subdirectory(converge)
add_subdirectory(scene)
