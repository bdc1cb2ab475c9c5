#pragma once
// Colours for charts and field pictures: a categorical palette for series and the viridis
// colormap for scalar fields (perceptually uniform, readable in grey and by colour-blind readers).
#include <cstdint>

namespace dem::plot {

struct Color {
  double r = 0, g = 0, b = 0, a = 1;  // components in [0,1], not premultiplied
};

// 0xRRGGBB → Color.
constexpr Color rgb(std::uint32_t hex, double alpha = 1.0) {
  return {((hex >> 16) & 0xff) / 255.0, ((hex >> 8) & 0xff) / 255.0, (hex & 0xff) / 255.0, alpha};
}
constexpr Color with_alpha(Color c, double alpha) {
  c.a = alpha;
  return c;
}

// k-th of 8 clearly distinguishable colours (Okabe–Ito based, cycles; negative k allowed).
Color palette(int k);

// Viridis colormap; t is clamped to [0,1] (NaN gives the low end).
Color viridis(double t);

}  // namespace dem::plot
