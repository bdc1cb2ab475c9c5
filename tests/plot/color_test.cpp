// The palette gives distinct colours that cycle, and viridis matches matplotlib's table.
#include <catch2/catch.hpp>

#include <cmath>

#include "plot/color.hpp"

using namespace dem::plot;

namespace {
double distance(const Color& a, const Color& b) { return std::hypot(a.r - b.r, a.g - b.g, a.b - b.b); }
double luminance(const Color& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }
}  // namespace

TEST_CASE("the palette's eight colours are clearly different from each other and from white", "[color]") {
  const Color white{1, 1, 1, 1};
  for (int i = 0; i < 8; ++i) {
    CHECK(distance(palette(i), white) > 0.35);
    for (int j = i + 1; j < 8; ++j) CHECK(distance(palette(i), palette(j)) > 0.2);
  }
}

TEST_CASE("the palette cycles, also for negative indices", "[color]") {
  CHECK(distance(palette(8), palette(0)) == 0.0);
  CHECK(distance(palette(13), palette(5)) == 0.0);
  CHECK(distance(palette(-1), palette(7)) == 0.0);
}

TEST_CASE("viridis runs from matplotlib's dark purple through teal to yellow", "[color]") {
  const Color lo = viridis(0), mid = viridis(0.5), hi = viridis(1);
  CHECK(lo.r == Approx(0.267004).margin(1e-6));
  CHECK(lo.g == Approx(0.004874).margin(1e-6));
  CHECK(lo.b == Approx(0.329415).margin(1e-6));
  // matplotlib's entries 127 and 128 are (0.128729, 0.563265, 0.551229) and (0.127568, 0.566949, 0.550556).
  CHECK(mid.r == Approx(0.1282).margin(0.004));
  CHECK(mid.g == Approx(0.5651).margin(0.004));
  CHECK(mid.b == Approx(0.5509).margin(0.004));
  CHECK(hi.r == Approx(0.993248).margin(1e-6));
  CHECK(hi.g == Approx(0.906157).margin(1e-6));
  CHECK(hi.b == Approx(0.143936).margin(1e-6));
}

TEST_CASE("viridis gets steadily lighter and clamps its argument", "[color]") {
  for (int k = 1; k <= 40; ++k) CHECK(luminance(viridis(k / 40.0)) > luminance(viridis((k - 1) / 40.0)));
  CHECK(distance(viridis(-3), viridis(0)) == 0.0);
  CHECK(distance(viridis(7), viridis(1)) == 0.0);
  CHECK(distance(viridis(std::nan("")), viridis(0)) == 0.0);
}

TEST_CASE("rgb reads a hex colour", "[color]") {
  const Color c = rgb(0xff8000, 0.5);
  CHECK(c.r == 1.0);
  CHECK(c.g == Approx(128 / 255.0));
  CHECK(c.b == 0.0);
  CHECK(c.a == 0.5);
}

TEST_CASE("with_alpha changes only the opacity", "[color]") {
  const Color c = with_alpha(palette(1), 0.25);
  CHECK(c.a == 0.25);
  CHECK(c.r == palette(1).r);
  CHECK(c.g == palette(1).g);
}

TEST_CASE("the failure types are clearly different colours: TST from tensile, CST from compressive", "[color]") {
  using namespace dem::plot;
  namespace fc = failure_colors;
  // CIE76 Delta E: a colour against itself 0, black against white 100.
  CHECK(color_difference(fc::tst, fc::tst) == 0);
  CHECK(color_difference(rgb(0x000000), rgb(0xffffff)) == Approx(100).margin(0.01));
  // Shades of one hue (the former orange and vermillion were 33 apart) would fail these.
  CHECK(color_difference(fc::tst, fc::tensile) > 45);
  CHECK(color_difference(fc::cst, fc::compressive) > 45);
  CHECK(color_difference(fc::tst, fc::cst) > 45);
  CHECK(color_difference(fc::tensile, fc::compressive) > 45);
  CHECK(color_difference(rgb(0xD55E00), rgb(0xE69F00)) < 45);
}
