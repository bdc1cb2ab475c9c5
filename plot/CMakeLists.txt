# Charts, field pictures and montages as PNG, PDF or SVG, drawn with Cairo. Users include "plot/chart.hpp" etc.
add_library(dem_plot STATIC
  color.cpp
  axis.cpp
  canvas.cpp
  clip.cpp
  chart.cpp
  field_picture.cpp
  montage.cpp
)
target_include_directories(dem_plot PUBLIC ${PROJECT_SOURCE_DIR})
# Cairo is public: the headers expose cairo_t for drawing into custom layouts.
target_link_libraries(dem_plot PUBLIC dem_common dem_flags PkgConfig::CAIRO)
