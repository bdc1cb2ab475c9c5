#pragma once
// Pictures of particle fields in world units (m): disks (particles), segments drawn over them in
// order (bonds, force chains, stress vectors), markers (bond breakages), with a title (on two
// lines if one would not fit), a legend, line keys (what a width or a length stands for), a
// viridis colorbar and a scale bar; as PNG, PDF or SVG. The window keeps its aspect ratio; y
// points up.
#include <optional>
#include <string>
#include <vector>

#include "plot/canvas.hpp"
#include "plot/color.hpp"

namespace dem::plot {

struct Disk {
  double x = 0, y = 0, r = 0;    // centre and radius, world units (m)
  Color fill;
  std::optional<Color> outline;  // thin rim, width scaled to the typical disk size
};

struct Segment {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // world units
  double width_px = 1.0;  // round caps
  Color color;
};

struct Marker {
  double x = 0, y = 0;   // world units
  double size_px = 3.0;  // diameter of the dot
  Color color;
};

struct LegendEntry {
  std::string label;
  Color color;
};

// A sample line in the side column that says what a line's width or length stands for (the
// force of a force chain, the stress of a principal stress segment).
struct LineKey {
  std::string label;
  Color color;
  double width_px = 1.0;
  double length = 0;  // world units (m): drawn at the picture's scale; 0: a short sample line
};

struct ColorBar {
  std::string label;
  double min = 0, max = 1;
  // The viridis colour the bar shows for value v (clamped to the ends).
  Color color(double v) const { return viridis(max != min ? (v - min) / (max - min) : 0.5); }
};

struct FieldPicture {
  std::string title;
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;  // world window (m), must be set; aspect kept, y up
  std::vector<Disk> disks;
  std::vector<Segment> segments;
  std::vector<Marker> markers;
  std::vector<LegendEntry> legend;   // listed on the right, above the colorbar
  std::vector<LineKey> line_keys;    // below the legend
  std::optional<ColorBar> colorbar;  // viridis, on the right
};

// Where things land on a picture `width` pixels wide (height follows from the window's aspect
// ratio plus margins for the title, scale bar, legend and colorbar).
struct FieldLayout {
  int width = 0, height = 0;  // image size
  Rect window;                // the world window on the image
  double scale = 1;           // pixels per world unit
  double xmin = 0, ymin = 0;
  double px(double x) const { return window.x + (x - xmin) * scale; }
  double py(double y) const { return window.bottom() - (y - ymin) * scale; }  // y up
};

// Throws std::runtime_error for width_px <= 0 or an empty / non-finite window.
FieldLayout field_layout(const FieldPicture& picture, int width_px = 1200);

// Throws as field_layout, and when the file cannot be written (message names the path).
void write_field_png(const FieldPicture& picture, const std::string& path, int width_px = 1200);

// Pictures in a grid of `columns` under an overall title; each panel is panel_width_px wide
// and a row is as tall as its tallest panel. Throws also for columns < 1.
void write_field_grid_png(const std::vector<FieldPicture>& pictures, int columns, const std::string& title,
                          const std::string& path, int panel_width_px = 800);

// The same in any of the image formats (PNG, PDF, SVG), whatever the path's extension.
void write_field(const FieldPicture& picture, const std::string& path, ImageFormat format, int width_px = 1200);
void write_field_grid(const std::vector<FieldPicture>& pictures, int columns, const std::string& title,
                      const std::string& path, ImageFormat format, int panel_width_px = 800);

// Draws the picture with its top-left corner at (x, y) of an existing context.
void draw_field(cairo_t* cr, const FieldPicture& picture, double x, double y, int width_px);

// A round length (1, 2 or 5 x 10^k m) of at most max_length, with a label in m, cm, mm or µm.
struct ScaleBar {
  double length = 0;
  std::string label;
};
ScaleBar nice_scale_bar(double max_length);

}  // namespace dem::plot
