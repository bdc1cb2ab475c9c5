#pragma once
// Line and point charts (stress–strain curves, calibration histories, sensitivity panels) as
// PNG, PDF or SVG: white background, framed plot area with light grid, ticks, axis labels, title,
// legend, error bars, shaded bands (a spread over seeds), log axes and an optional secondary y
// axis on the right. The legend sits in the top-right corner of the plot area, or in another
// corner if that one hides no data; if every corner would hide data, in a strip below the plot.
// Titles too long for the panel are shrunk to fit.
#include <optional>
#include <string>
#include <vector>

#include "plot/axis.hpp"
#include "plot/canvas.hpp"
#include "plot/color.hpp"

namespace dem::plot {

enum class Style { line, points, line_points };

struct Series {
  std::string label;              // empty: not in the legend
  std::vector<double> x, y;       // same size; NaN/inf points are skipped and break the line
  std::vector<double> y_error;    // optional symmetric error bars (empty or same size as y)
  std::vector<double> band_low, band_high;  // optional shaded band under the line (empty or same size as y)
  Style style = Style::line;
  std::optional<Color> color;     // default palette(index of series)
  bool right_axis = false;        // plotted against the secondary y axis (y2)
  double width = 1.5;             // line width in px
  bool dashed = false;
};

struct Axis {
  std::string label;
  bool log = false;
  std::optional<double> min, max;  // fixed bounds; unset ones come from the data (auto_range)
};

struct Chart {
  std::string title;
  Axis x, y, y2;  // y2 drawn only if some series has right_axis
  std::vector<Series> series;
  bool legend = true;
};

// Throws std::runtime_error for width/height <= 0, series whose x, y, y_error sizes disagree,
// invalid fixed axis bounds, or when the file cannot be written (message names the path).
void write_chart_png(const Chart& chart, const std::string& path, int width = 900, int height = 600);

// Charts in a grid of `columns` (row by row), each panel_width x panel_height, under an overall
// title (none if empty). Throws also for columns < 1.
void write_chart_grid_png(const std::vector<Chart>& charts, int columns, const std::string& title,
                          const std::string& path, int panel_width = 700, int panel_height = 480);

// The same in any of the image formats (PNG, PDF, SVG), whatever the path's extension.
void write_chart(const Chart& chart, const std::string& path, ImageFormat format, int width = 900, int height = 600);
void write_chart_grid(const std::vector<Chart>& charts, int columns, const std::string& title, const std::string& path,
                      ImageFormat format, int panel_width = 700, int panel_height = 480);

// Draws the chart into `panel` of an existing context (for custom layouts).
void draw_chart(cairo_t* cr, const Chart& chart, const Rect& panel);

// Where the framed plot area of a width x height chart lies (pixels, y down), e.g. to find
// data in a rendered image.
Rect chart_plot_area(const Chart& chart, int width, int height);

}  // namespace dem::plot
