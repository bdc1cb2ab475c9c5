#include "plot/canvas.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>

#include <algorithm>
#include <stdexcept>

namespace dem::plot {

Canvas::Canvas(int width, int height) : width_(width), height_(height) {
  if (width <= 0 || height <= 0)
    throw std::runtime_error("plot: image size must be positive, got " + std::to_string(width) + " x " +
                             std::to_string(height));
  surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  if (const cairo_status_t st = cairo_surface_status(surface_); st != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface_);
    throw std::runtime_error("plot: cannot create a " + std::to_string(width) + " x " + std::to_string(height) +
                             " image: " + cairo_status_to_string(st));
  }
  cr_ = cairo_create(surface_);
  cairo_set_antialias(cr_, CAIRO_ANTIALIAS_GOOD);
  cairo_set_source_rgb(cr_, 1, 1, 1);
  cairo_paint(cr_);
}

Canvas::~Canvas() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

void Canvas::write_png(const std::string& path) const {
  auto fail = [&path](cairo_status_t st) {
    throw std::runtime_error("plot: cannot write PNG '" + path + "': " + cairo_status_to_string(st));
  };
  if (const cairo_status_t st = cairo_status(cr_); st != CAIRO_STATUS_SUCCESS) fail(st);
  if (const cairo_status_t st = cairo_surface_status(surface_); st != CAIRO_STATUS_SUCCESS) fail(st);
  cairo_surface_flush(surface_);
  if (const cairo_status_t st = cairo_surface_write_to_png(surface_, path.c_str()); st != CAIRO_STATUS_SUCCESS)
    fail(st);
}

std::string to_string(ImageFormat f) {
  switch (f) {
    case ImageFormat::pdf: return "pdf";
    case ImageFormat::svg: return "svg";
    default: return "png";
  }
}

ImageFormat image_format(const std::string& name) {
  if (name == "png") return ImageFormat::png;
  if (name == "pdf") return ImageFormat::pdf;
  if (name == "svg") return ImageFormat::svg;
  throw std::invalid_argument("unknown image format '" + name + "' (allowed: png, pdf, svg)");
}

std::vector<ImageFormat> image_formats(const std::string& list) {
  std::vector<ImageFormat> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string name = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (name.empty()) throw std::invalid_argument("an empty image format in '" + list + "' (allowed: png, pdf, svg)");
    const ImageFormat f = image_format(name);
    if (std::find(out.begin(), out.end(), f) != out.end())
      throw std::invalid_argument("image format '" + name + "' given twice");
    out.push_back(f);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

void write_image(int width, int height, ImageFormat format, const std::string& path,
                 const std::function<void(cairo_t*)>& draw) {
  if (format == ImageFormat::png) {
    Canvas canvas(width, height);
    draw(canvas.cr());
    canvas.write_png(path);
    return;
  }
  if (width <= 0 || height <= 0)
    throw std::runtime_error("plot: image size must be positive, got " + std::to_string(width) + " x " +
                             std::to_string(height) + " for '" + path + "'");
  cairo_surface_t* surface = format == ImageFormat::pdf ? cairo_pdf_surface_create(path.c_str(), width, height)
                                                        : cairo_svg_surface_create(path.c_str(), width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_status_t st = cairo_status(cr);
  if (st == CAIRO_STATUS_SUCCESS) {
    draw(cr);
    st = cairo_status(cr);
  }
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  if (st == CAIRO_STATUS_SUCCESS) st = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (st != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("plot: cannot write " + to_string(format) + " '" + path + "': " + cairo_status_to_string(st));
}

void set_color(cairo_t* cr, const Color& c) { cairo_set_source_rgba(cr, c.r, c.g, c.b, c.a); }

void set_font(cairo_t* cr, double size_px, bool bold) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size_px);
}

double font_size(cairo_t* cr) {
  cairo_matrix_t m;
  cairo_get_font_matrix(cr, &m);
  return m.xx;
}

double text_width(cairo_t* cr, const std::string& text) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  return e.x_advance;
}

double fit_font(cairo_t* cr, const std::string& text, double max_width, double min_size) {
  double size = font_size(cr);
  const double w = text_width(cr, text);
  if (w > max_width && w > 0) {
    size = std::max(min_size, size * max_width / w);
    cairo_set_font_size(cr, size);
  }
  return size;
}

double cap_height(cairo_t* cr) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, "H", &e);
  return -e.y_bearing;
}

void draw_text(cairo_t* cr, const std::string& text, double x, double y, double ax, double ay, double angle) {
  if (text.empty()) return;
  const double w = text_width(cr, text), h = cap_height(cr);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  if (angle != 0.0) cairo_rotate(cr, angle);
  cairo_move_to(cr, -ax * w, (1.0 - ay) * h);
  cairo_show_text(cr, text.c_str());
  cairo_new_path(cr);
  cairo_restore(cr);
}

}  // namespace dem::plot
