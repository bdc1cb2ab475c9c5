# Stress fields, ParaView (VTK) snapshots and Figs 6-9 style pictures of a simulation state.
# Users include "fields/particle_stress.hpp", "fields/vtk_writer.hpp", "fields/snapshot_pictures.hpp".
add_library(dem_fields STATIC
  particle_stress.cpp
  vtk_writer.cpp
  pvd_collection.cpp
  snapshot_pictures.cpp
)
target_link_libraries(dem_fields PUBLIC dem_engine dem_plot dem_flags)
