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

// The bond failure types, in charts and field pictures alike: TST red and CST blue as in the
// paper's Fig. 9; the pure tensile and compressive failures (f = 1, f = 0) on the same sides in
// colours clearly apart from them (and from each other), not shades of the same hue.
namespace failure_colors {
inline constexpr Color tensile = rgb(0xCC79A7);      // reddish purple (Okabe-Ito)
inline constexpr Color compressive = rgb(0x009E73);  // bluish green (Okabe-Ito)
inline constexpr Color tst = rgb(0xD62728);          // red
inline constexpr Color cst = rgb(0x0B5FD6);          // blue
}  // namespace failure_colors

// CIE76 colour difference (Delta E in CIELAB, D65) between two colours, alpha ignored: above
// about 20, two colours read as different colours, not shades.
double color_difference(const Color& a, const Color& b);

// k-th of 8 clearly distinguishable colours (Okabe–Ito based, cycles; negative k allowed).
Color palette(int k);

// Viridis colormap; t is clamped to [0,1] (NaN gives the low end).
Color viridis(double t);

}  // namespace dem::plot
