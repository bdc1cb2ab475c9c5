// Charts written as PNG and read back: size, where lines land, gaps, axes, errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <iterator>

#include "plot/chart.hpp"
#include "png_reader.hpp"

using namespace dem::plot;
using namespace plot_test;
using Catch::Matchers::Contains;

namespace {
const Color red{1, 0, 0, 1};
const Color blue{0, 0, 1, 1};

bool is_red(const Rgb& p) { return p.r > 200 && p.g < 70 && p.b < 70; }
bool is_blue(const Rgb& p) { return p.b > 200 && p.r < 70 && p.g < 70; }

// A unit-square chart with fixed axes, so data positions are known exactly.
Chart unit_chart() {
  Chart c;
  c.x.min = 0;
  c.x.max = 1;
  c.y.min = 0;
  c.y.max = 1;
  c.legend = false;
  return c;
}

Series flat(double y, Color col, double width = 6) {
  Series s;
  s.x = {0, 1};
  s.y = {y, y};
  s.color = col;
  s.width = width;
  return s;
}
}  // namespace

TEST_CASE("a chart PNG reads back with the requested size", "[chart]") {
  TempDir dir;
  Chart c;
  c.title = "Stress-strain";
  c.x.label = "axial strain";
  c.y.label = "stress (MPa)";
  Series s;
  s.label = "UCS";
  s.x = {0, 0.001, 0.002, 0.003};
  s.y = {0, 4, 7, 6};
  c.series.push_back(s);
  const std::string path = dir.file("chart.png");
  write_chart_png(c, path, 640, 410);
  const Image img = read_png(path);
  CHECK(img.width == 640);
  CHECK(img.height == 410);
  CHECK(is_white(img.at(2, 2)));
}

TEST_CASE("a thick red line at y = 0.5 lies on the middle row of the plot area", "[chart]") {
  TempDir dir;
  Chart c = unit_chart();
  c.series.push_back(flat(0.5, red));
  const std::string path = dir.file("line.png");
  write_chart_png(c, path, 900, 600);
  const Image img = read_png(path);
  const Rect a = chart_plot_area(c, 900, 600);
  REQUIRE(a.w > 600);
  REQUIRE(a.h > 400);
  const double mid = a.y + 0.5 * a.h;
  CHECK(is_red(img.at(a.x + 0.5 * a.w, mid)));
  CHECK(is_red(img.at(a.x + 0.1 * a.w, mid)));
  CHECK_FALSE(any_in(img, a.x, a.y + 2, a.right(), a.y + 0.4 * a.h, is_red));
  CHECK_FALSE(any_in(img, a.x, a.y + 0.6 * a.h, a.right(), a.bottom() - 2, is_red));
  // Outside the plot area there is no data colour at all.
  CHECK_FALSE(any_in(img, 0, 0, a.x - 1, img.height, is_red));
}

TEST_CASE("a NaN value breaks the line instead of joining across it", "[chart]") {
  TempDir dir;
  Chart c = unit_chart();
  Series s = flat(0.5, red);
  s.x = {0, 0.25, 0.5, 0.75, 1};
  s.y = {0.5, 0.5, NAN, 0.5, 0.5};
  c.series.push_back(s);
  const std::string path = dir.file("gap.png");
  write_chart_png(c, path);
  const Image img = read_png(path);
  const Rect a = chart_plot_area(c, 900, 600);
  const double mid = a.y + 0.5 * a.h;
  CHECK(is_red(img.at(a.x + 0.125 * a.w, mid)));
  CHECK(is_red(img.at(a.x + 0.875 * a.w, mid)));
  CHECK_FALSE(any_in(img, a.x + 0.3 * a.w, mid - 5, a.x + 0.7 * a.w, mid + 5, is_red));
}

TEST_CASE("on a log y axis the geometric mean of the bounds is drawn mid-height", "[chart]") {
  TempDir dir;
  Chart c = unit_chart();
  c.y.log = true;
  c.y.min = 1;
  c.y.max = 100;
  c.series.push_back(flat(10, red));
  const std::string path = dir.file("log.png");
  write_chart_png(c, path);
  const Image img = read_png(path);
  const Rect a = chart_plot_area(c, 900, 600);
  CHECK(is_red(img.at(a.x + 0.5 * a.w, a.y + 0.5 * a.h)));
  CHECK_FALSE(any_in(img, a.x, a.y + 2, a.right(), a.y + 0.4 * a.h, is_red));
}

TEST_CASE("a right-axis series is placed by the secondary y axis and narrows the plot", "[chart]") {
  TempDir dir;
  Chart c = unit_chart();
  const Rect without = chart_plot_area(c, 900, 600);
  c.y2.min = 0;
  c.y2.max = 10;
  c.y2.label = "porosity (%)";
  Series s = flat(7.5, blue);
  s.right_axis = true;
  c.series.push_back(s);
  const Rect a = chart_plot_area(c, 900, 600);
  CHECK(a.right() < without.right() - 20);  // room for the right-hand ticks and label
  const std::string path = dir.file("y2.png");
  write_chart_png(c, path);
  const Image img = read_png(path);
  CHECK(is_blue(img.at(a.x + 0.5 * a.w, a.y + 0.25 * a.h)));
  CHECK_FALSE(any_in(img, a.x, a.y + 0.4 * a.h, a.right(), a.bottom() - 2, is_blue));
}

TEST_CASE("error bars span y - e to y + e", "[chart]") {
  TempDir dir;
  Chart c = unit_chart();
  Series s;
  s.x = {0.5};
  s.y = {0.5};
  s.y_error = {0.25};
  s.style = Style::points;
  s.color = red;
  s.width = 3;
  c.series.push_back(s);
  const std::string path = dir.file("err.png");
  write_chart_png(c, path);
  const Image img = read_png(path);
  const Rect a = chart_plot_area(c, 900, 600);
  const double x = a.x + 0.5 * a.w;
  auto row = [&a](double v) { return a.bottom() - v * a.h; };
  CHECK(any_in(img, x - 2, row(0.7), x + 2, row(0.7) + 1, is_red));
  CHECK(any_in(img, x - 2, row(0.3), x + 2, row(0.3) + 1, is_red));
  CHECK(any_in(img, x - 4, row(0.75) - 1, x - 2, row(0.75) + 1, is_red));  // the cap, wider than the bar
  CHECK_FALSE(any_in(img, x - 3, row(0.95), x + 3, row(0.8), is_red));
  CHECK_FALSE(any_in(img, x - 3, row(0.2), x + 3, row(0.05), is_red));
}

TEST_CASE("an empty chart and a series without points still render, with the legend", "[chart]") {
  TempDir dir;
  const std::string empty = dir.file("empty.png");
  REQUIRE_NOTHROW(write_chart_png(Chart{}, empty));
  CHECK(read_png(empty).width == 900);

  Chart c;
  Series s;
  s.label = "no data yet";
  s.color = red;
  s.width = 4;
  c.series.push_back(s);
  const std::string path = dir.file("legend_only.png");
  REQUIRE_NOTHROW(write_chart_png(c, path));
  const Image img = read_png(path);
  const Rect a = chart_plot_area(c, 900, 600);
  // The legend sample sits in the top-right corner of the plot area.
  CHECK(any_in(img, a.x + 0.5 * a.w, a.y, a.right(), a.y + 0.3 * a.h, is_red));
}

TEST_CASE("a chart grid is columns panels wide with a title strip on top", "[chart]") {
  TempDir dir;
  std::vector<Chart> charts(4, unit_chart());
  for (auto& c : charts) c.series.push_back(flat(0.5, red));
  const std::string path = dir.file("grid.png");
  write_chart_grid_png(charts, 2, "Fig. 4", path, 500, 300);
  const Image img = read_png(path);
  CHECK(img.width == 1000);
  CHECK(img.height > 600);
  CHECK(img.height < 700);
  // Each of the four panels holds its red line.
  const Rect a = chart_plot_area(charts[0], 500, 300);
  const int top = img.height - 600;
  for (int k = 0; k < 4; ++k) {
    const double ox = (k % 2) * 500, oy = top + (k / 2) * 300;
    CHECK(is_red(img.at(ox + a.x + 0.5 * a.w, oy + a.y + 0.5 * a.h)));
  }
}

TEST_CASE("writing a chart into a missing directory throws with the path", "[chart]") {
  TempDir dir;
  const std::string path = dir.file("no/such/dir/chart.png");
  CHECK_THROWS_WITH(write_chart_png(unit_chart(), path), Contains(path));
  CHECK_THROWS_WITH(write_chart_grid_png({unit_chart()}, 1, "", path), Contains(path));
}

TEST_CASE("invalid chart inputs throw", "[chart]") {
  TempDir dir;
  const std::string path = dir.file("bad.png");
  CHECK_THROWS_AS(write_chart_png(unit_chart(), path, 0, 600), std::runtime_error);
  CHECK_THROWS_AS(write_chart_png(unit_chart(), path, 900, -1), std::runtime_error);
  CHECK_THROWS_AS(write_chart_grid_png({unit_chart()}, 0, "", path), std::runtime_error);
  Chart c = unit_chart();
  Series s;
  s.label = "ragged";
  s.x = {1, 2, 3};
  s.y = {1, 2};
  c.series.push_back(s);
  CHECK_THROWS_WITH(write_chart_png(c, path), Contains("ragged"));
  c.series[0].y = {1, 2, 3};
  c.series[0].y_error = {0.1};
  CHECK_THROWS_AS(write_chart_png(c, path), std::runtime_error);
  Chart log_zero = unit_chart();
  log_zero.y.log = true;  // fixed minimum 0 on a log axis
  CHECK_THROWS_AS(write_chart_png(log_zero, path), std::runtime_error);
  CHECK_FALSE(std::filesystem::exists(path));
}

TEST_CASE("the legend leaves the top-right corner when it would hide data there", "[chart]") {
  TempDir dir;
  Chart c = unit_chart();
  c.legend = true;
  Series s = flat(0.95, red);
  s.label = "a curve along the top of the plot";
  c.series.push_back(s);
  const std::string path = dir.file("legend.png");
  write_chart_png(c, path);
  const Image img = read_png(path);
  const Rect a = chart_plot_area(c, 900, 600);
  const double top = a.bottom() - 0.95 * a.h;
  CHECK(is_red(img.at(a.x + 0.95 * a.w, top)));
  CHECK(is_red(img.at(a.x + 0.05 * a.w, top)));
  // The legend's sample line is now in a lower corner.
  CHECK(any_in(img, a.x, a.y + 0.5 * a.h, a.right(), a.bottom() - 4, is_red));
}

TEST_CASE("when every corner would hide data, the legend goes in a strip below the plot", "[chart][legend]") {
  TempDir dir;
  Chart c = unit_chart();
  c.legend = true;
  c.x.label = "x";
  // Lines along the top and the bottom: every corner of the plot area has data.
  Series top = flat(0.97, red), bottom = flat(0.03, blue);
  top.label = "top line";
  bottom.label = "bottom line";
  c.series = {top, bottom};
  const Rect inside = chart_plot_area(Chart{c.title, c.x, c.y, c.y2, c.series, false}, 900, 600);
  const Rect a = chart_plot_area(c, 900, 600);
  CHECK(a.bottom() < inside.bottom() - 10);  // room made for the strip
  const std::string path = dir.file("strip.png");
  write_chart_png(c, path);
  const Image img = read_png(path);
  // The plot area holds only the two lines: no legend box, no sample line in the middle rows.
  CHECK_FALSE(any_in(img, a.x + 2, a.y + 0.03 * a.h + 8, a.right() - 2, a.bottom() - 0.03 * a.h - 8,
                     [](const Rgb& p) { return !is_white(p) && !(p.r == p.g && p.g == p.b); }));
  // The legend's sample lines are below the x axis label, in both colours.
  CHECK(any_in(img, 0, a.bottom() + 30, 900, 600, is_red));
  CHECK(any_in(img, 0, a.bottom() + 30, 900, 600, is_blue));
}

TEST_CASE("a title longer than its panel is shrunk to fit, never cut at the edges", "[chart][title]") {
  TempDir dir;
  Chart c = unit_chart();
  c.series.push_back(flat(0.5, red));
  c.title = "(d) alpha = 20 % (3 seeds: mean, band min-max) with a rather long explanation of what it shows";
  const std::string path = dir.file("title.png");
  write_chart_png(c, path, 500, 400);
  const Image img = read_png(path);
  const Rect a = chart_plot_area(c, 500, 400);
  const auto ink = [](const Rgb& p) { return p.r < 120 && p.g < 120 && p.b < 120; };
  CHECK(any_in(img, 0, 0, 500, a.y - 2, ink));  // the title is there
  CHECK_FALSE(any_in(img, 0, 0, 6, a.y - 2, ink));  // and clear of both edges
  CHECK_FALSE(any_in(img, 494, 0, 500, a.y - 2, ink));
}

TEST_CASE("a band is shaded between its low and high values under the line", "[chart][band]") {
  TempDir dir;
  Chart c = unit_chart();
  Series s = flat(0.5, blue, 2);
  s.band_low = {0.3, 0.3};
  s.band_high = {0.7, 0.7};
  c.series.push_back(s);
  const std::string path = dir.file("band.png");
  write_chart_png(c, path);
  const Image img = read_png(path);
  const Rect a = chart_plot_area(c, 900, 600);
  const auto tint = [](const Rgb& p) { return p.b > 200 && p.r < 225 && p.r > 120; };  // light blue
  CHECK(tint(img.at(a.x + 0.5 * a.w, a.bottom() - 0.6 * a.h)));
  CHECK(tint(img.at(a.x + 0.5 * a.w, a.bottom() - 0.4 * a.h)));
  CHECK(is_white(img.at(a.x + 0.5 * a.w + 0.5, a.bottom() - 0.9 * a.h)));
  CHECK(is_white(img.at(a.x + 0.5 * a.w + 0.5, a.bottom() - 0.1 * a.h)));
  s.band_high = {0.7};
  c.series = {s};
  CHECK_THROWS_WITH(write_chart_png(c, dir.file("bad.png")), Contains("band"));
}

TEST_CASE("charts are written as PDF and SVG too", "[chart][format]") {
  TempDir dir;
  Chart c = unit_chart();
  c.title = "a chart";
  c.series.push_back(flat(0.5, red));
  write_chart(c, dir.file("c.pdf"), ImageFormat::pdf);
  write_chart_grid({c, c}, 2, "two", dir.file("g.svg"), ImageFormat::svg);
  std::ifstream pdf(dir.file("c.pdf"), std::ios::binary), svg(dir.file("g.svg"));
  std::string head(5, '\0');
  pdf.read(head.data(), 5);
  CHECK(head == "%PDF-");
  const std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  CHECK_THAT(text, Contains("<svg") && Contains("width=\"1400"));
  CHECK(image_formats("png,pdf,svg") == std::vector<ImageFormat>{ImageFormat::png, ImageFormat::pdf, ImageFormat::svg});
  CHECK_THROWS_WITH(image_formats("png,jpg"), Contains("'jpg'") && Contains("png, pdf, svg"));
  CHECK_THROWS_WITH(image_formats("png,png"), Contains("twice"));
  CHECK_THROWS_WITH(image_formats(""), Contains("empty"));
}
