#pragma once
// A white RGB image with its Cairo context, written as PNG; the same drawing as a PDF or SVG
// file (write_image); plus the few text and colour helpers the charts and field pictures share.
#include <cairo.h>

#include <functional>
#include <string>
#include <vector>

#include "plot/color.hpp"

namespace dem::plot {

// A rectangle in pixels, y down (Cairo's device space).
struct Rect {
  double x = 0, y = 0, w = 0, h = 0;
  double right() const { return x + w; }
  double bottom() const { return y + h; }
};

// Owns an anti-aliased RGB24 image surface, filled white. Not copyable.
class Canvas {
 public:
  // Throws std::runtime_error for sizes <= 0 or when Cairo cannot create the surface.
  Canvas(int width, int height);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  cairo_t* cr() const { return cr_; }
  int width() const { return width_; }
  int height() const { return height_; }

  // Throws std::runtime_error naming the path if drawing failed or the file cannot be written.
  void write_png(const std::string& path) const;

 private:
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
  int width_ = 0, height_ = 0;
};

// PNG (raster), PDF and SVG (vector, one pixel drawn as one point).
enum class ImageFormat { png, pdf, svg };
std::string to_string(ImageFormat f);  // "png", "pdf", "svg": also the file extension
// "png", "pdf" or "svg"; anything else throws std::invalid_argument listing them.
ImageFormat image_format(const std::string& name);
// "png,pdf" -> {png, pdf}; an empty, unknown or repeated name throws std::invalid_argument.
std::vector<ImageFormat> image_formats(const std::string& list);

// Draws with `draw` on a white width x height page and writes it to `path` in `format`
// (whatever the path's extension). Throws std::runtime_error naming the path when the surface
// cannot be made, drawing failed or the file cannot be written.
void write_image(int width, int height, ImageFormat format, const std::string& path,
                 const std::function<void(cairo_t*)>& draw);

void set_color(cairo_t* cr, const Color& c);
void set_font(cairo_t* cr, double size_px, bool bold = false);
double font_size(cairo_t* cr);  // of the current font, px

double text_width(cairo_t* cr, const std::string& text);
// Shrinks the current font until `text` is at most max_width wide, not below min_size px;
// returns the size set.
double fit_font(cairo_t* cr, const std::string& text, double max_width, double min_size);
// Height of capital letters in the current font: the box text is aligned by.
double cap_height(cairo_t* cr);

// Draws text so that the point (x, y) sits at fraction (ax, ay) of its box: ax 0/0.5/1 =
// left/centre/right, ay 0/0.5/1 = cap top/middle/baseline. angle (radians, clockwise on
// screen) turns the text about (x, y); -pi/2 reads bottom to top.
void draw_text(cairo_t* cr, const std::string& text, double x, double y, double ax, double ay,
               double angle = 0.0);

}  // namespace dem::plot
