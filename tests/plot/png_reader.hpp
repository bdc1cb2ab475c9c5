#pragma once
// Test helpers: a scratch directory that cleans itself up, and PNG pixels read back with Cairo.
#include <cairo.h>

#include <cstdint>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "plot/color.hpp"
#include "support/temp_dir.hpp"

namespace plot_test {

struct TempDir : dem::testing::TempDir {
  TempDir() : dem::testing::TempDir("dem_plot_test") {}
};

struct Rgb {
  int r = 0, g = 0, b = 0;
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint32_t> pixels;  // Cairo's native 0xAARRGGBB / 0xXXRRGGBB

  Rgb at(double x, double y) const {
    const int i = static_cast<int>(x), j = static_cast<int>(y);
    if (i < 0 || j < 0 || i >= width || j >= height) throw std::out_of_range("pixel outside the image");
    const std::uint32_t p = pixels[static_cast<std::size_t>(j) * width + i];
    return {static_cast<int>((p >> 16) & 0xff), static_cast<int>((p >> 8) & 0xff), static_cast<int>(p & 0xff)};
  }
};

inline Image read_png(const std::string& path) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    throw std::runtime_error("cannot read " + path);
  }
  Image img;
  img.width = cairo_image_surface_get_width(s);
  img.height = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* data = cairo_image_surface_get_data(s);
  img.pixels.resize(static_cast<std::size_t>(img.width) * img.height);
  for (int j = 0; j < img.height; ++j)
    for (int i = 0; i < img.width; ++i)
      img.pixels[static_cast<std::size_t>(j) * img.width + i] =
          *reinterpret_cast<const std::uint32_t*>(data + static_cast<std::size_t>(j) * stride + 4 * i);
  cairo_surface_destroy(s);
  return img;
}

// Within `tol` (0..255 per channel) of colour c.
inline bool near(const Rgb& p, const dem::plot::Color& c, int tol = 30) {
  auto ch = [](double v) { return static_cast<int>(v * 255 + 0.5); };
  return std::abs(p.r - ch(c.r)) <= tol && std::abs(p.g - ch(c.g)) <= tol && std::abs(p.b - ch(c.b)) <= tol;
}

inline bool is_white(const Rgb& p) { return p.r == 255 && p.g == 255 && p.b == 255; }

// Some pixel of the rectangle [x0, x1) x [y0, y1) (clamped to the image) satisfies `pred`.
template <class Pred>
bool any_in(const Image& img, double x0, double y0, double x1, double y1, Pred pred) {
  for (int j = std::max(0, static_cast<int>(y0)); j < std::min(img.height, static_cast<int>(y1)); ++j)
    for (int i = std::max(0, static_cast<int>(x0)); i < std::min(img.width, static_cast<int>(x1)); ++i)
      if (pred(img.at(i, j))) return true;
  return false;
}

}  // namespace plot_test
