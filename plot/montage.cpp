#include "plot/montage.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace dem::plot {

namespace {
constexpr Color kInk = rgb(0x222222);
using Surface = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
}  // namespace

void write_montage(const std::vector<MontagePanel>& panels, int columns, const std::string& title,
                   const std::string& path, ImageFormat format, int panel_width_px) {
  if (panels.empty()) throw std::runtime_error("plot: a montage needs at least one picture ('" + path + "')");
  if (columns < 1) throw std::runtime_error("plot: a montage needs at least one column ('" + path + "')");
  if (panel_width_px <= 0) throw std::runtime_error("plot: panel width must be positive ('" + path + "')");
  std::vector<Surface> images;
  std::vector<double> heights;  // scaled to the panel width
  for (const auto& p : panels) {
    Surface s(cairo_image_surface_create_from_png(p.png.c_str()), &cairo_surface_destroy);
    if (cairo_surface_status(s.get()) != CAIRO_STATUS_SUCCESS)
      throw std::runtime_error("plot: cannot read PNG '" + p.png + "': " + cairo_status_to_string(cairo_surface_status(s.get())));
    const int w = cairo_image_surface_get_width(s.get()), h = cairo_image_surface_get_height(s.get());
    heights.push_back(static_cast<double>(h) * panel_width_px / std::max(1, w));
    images.push_back(std::move(s));
  }
  const int n = static_cast<int>(panels.size());
  const int cols = std::clamp(n, 1, columns);
  const int rows = (n + cols - 1) / cols;
  const double scale = std::clamp(panel_width_px / 800.0, 0.9, 1.6);
  const double title_font = 22 * scale, caption_font = 18 * scale;
  const double title_h = title.empty() ? 0 : std::ceil(2.4 * title_font);
  const double caption_h = std::ceil(2.0 * caption_font);
  std::vector<double> row_h(static_cast<std::size_t>(rows), 0.0);
  for (int k = 0; k < n; ++k)
    row_h[static_cast<std::size_t>(k / cols)] =
        std::max(row_h[static_cast<std::size_t>(k / cols)], caption_h + heights[static_cast<std::size_t>(k)]);
  double height = title_h;
  for (double h : row_h) height += h;
  const int width = cols * panel_width_px;
  write_image(width, static_cast<int>(std::ceil(height)), format, path, [&](cairo_t* cr) {
    double y = title_h;
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      if (k > 0 && k % cols == 0) y += row_h[static_cast<std::size_t>(k / cols - 1)];
      const double x = (k % cols) * panel_width_px;
      set_font(cr, caption_font, true);
      fit_font(cr, panels[i].caption, 0.96 * panel_width_px, 0.6 * caption_font);
      set_color(cr, kInk);
      draw_text(cr, panels[i].caption, x + 0.5 * panel_width_px, y + 0.5 * caption_h, 0.5, 0.5);
      cairo_save(cr);
      cairo_translate(cr, x, y + caption_h);
      const double f = static_cast<double>(panel_width_px) / cairo_image_surface_get_width(images[i].get());
      cairo_scale(cr, f, f);
      cairo_set_source_surface(cr, images[i].get(), 0, 0);
      cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_GOOD);
      cairo_paint(cr);
      cairo_restore(cr);
    }
    if (!title.empty()) {
      set_font(cr, title_font, true);
      fit_font(cr, title, 0.96 * width, 0.6 * title_font);
      set_color(cr, kInk);
      draw_text(cr, title, 0.5 * width, 0.55 * title_h, 0.5, 0.5);
    }
  });
}

}  // namespace dem::plot
