#pragma once
// A white RGB image with its Cairo context, written as PNG, plus the few text and colour
// helpers the charts and field pictures share.
#include <cairo.h>

#include <string>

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

void set_color(cairo_t* cr, const Color& c);
void set_font(cairo_t* cr, double size_px, bool bold = false);
double font_size(cairo_t* cr);  // of the current font, px

double text_width(cairo_t* cr, const std::string& text);
// Height of capital letters in the current font: the box text is aligned by.
double cap_height(cairo_t* cr);

// Draws text so that the point (x, y) sits at fraction (ax, ay) of its box: ax 0/0.5/1 =
// left/centre/right, ay 0/0.5/1 = cap top/middle/baseline. angle (radians, clockwise on
// screen) turns the text about (x, y); -pi/2 reads bottom to top.
void draw_text(cairo_t* cr, const std::string& text, double x, double y, double ax, double ay,
               double angle = 0.0);

}  // namespace dem::plot
