// Field pictures written as PNG and read back: disks, segments, markers, y up, aspect, errors.
#include <catch2/catch.hpp>

#include <chrono>
#include <random>

#include "plot/field_picture.hpp"
#include "png_reader.hpp"

using namespace dem::plot;
using namespace plot_test;
using Catch::Matchers::Contains;

namespace {
const Color blue{0, 0, 1, 1};
const Color red{1, 0, 0, 1};
const Color green{0, 0.6, 0, 1};
const Color magenta{1, 0, 1, 1};

FieldPicture unit_window() {
  FieldPicture p;
  p.xmin = 0;
  p.xmax = 1;
  p.ymin = 0;
  p.ymax = 1;
  return p;
}
}  // namespace

TEST_CASE("a blue disk in the middle of the window gives a blue centre and white corners", "[field]") {
  TempDir dir;
  FieldPicture p = unit_window();
  p.title = "one disk";
  p.disks.push_back({0.5, 0.5, 0.2, blue, Color{0, 0, 0, 1}});
  const std::string path = dir.file("disk.png");
  write_field_png(p, path, 600);
  const Image img = read_png(path);
  const FieldLayout L = field_layout(p, 600);
  CHECK(img.width == 600);
  CHECK(img.height == L.height);
  CHECK(near(img.at(L.px(0.5), L.py(0.5)), blue, 5));
  CHECK(near(img.at(L.px(0.65), L.py(0.5)), blue, 5));
  CHECK_FALSE(near(img.at(L.px(0.75), L.py(0.5)), blue, 100));  // 0.25 from the centre: outside
  CHECK(is_white(img.at(1, 1)));
  CHECK(is_white(img.at(L.px(0.05), L.py(0.05))));
  CHECK(is_white(img.at(img.width - 2, img.height - 2)));
}

TEST_CASE("the window keeps its aspect ratio with y pointing up", "[field]") {
  FieldPicture p;
  p.xmin = -0.02;
  p.xmax = 0.02;
  p.ymin = 0;
  p.ymax = 0.08;
  const FieldLayout L = field_layout(p, 800);
  CHECK(L.window.h == Approx(2 * L.window.w));
  CHECK(L.py(0.08) == Approx(L.window.y));
  CHECK(L.py(0.0) == Approx(L.window.bottom()));
  CHECK(L.px(-0.02) == Approx(L.window.x));
  CHECK(L.px(0.02) == Approx(L.window.right()));
  CHECK(L.height > L.window.h);

  TempDir dir;
  p.disks.push_back({0.0, 0.07, 0.005, red, {}});
  const std::string path = dir.file("tall.png");
  write_field_png(p, path, 800);
  const Image img = read_png(path);
  CHECK(img.height == L.height);
  CHECK(near(img.at(L.px(0.0), L.window.y + 0.125 * L.window.h), red, 5));  // near the top
  CHECK(is_white(img.at(L.px(0.0), L.window.y + 0.875 * L.window.h)));      // not mirrored
}

TEST_CASE("segments are drawn over disks in their own colour, markers over both", "[field]") {
  TempDir dir;
  FieldPicture p = unit_window();
  p.disks.push_back({0.5, 0.5, 0.3, blue, {}});
  p.segments.push_back({0.1, 0.5, 0.9, 0.5, 8.0, green});
  p.markers.push_back({0.7, 0.5, 14.0, magenta});
  const std::string path = dir.file("segments.png");
  write_field_png(p, path, 800);
  const Image img = read_png(path);
  const FieldLayout L = field_layout(p, 800);
  CHECK(near(img.at(L.px(0.5), L.py(0.5)), green, 5));  // over the disk
  CHECK(near(img.at(L.px(0.15), L.py(0.5)), green, 5)); // beyond the disk
  CHECK(near(img.at(L.px(0.5), L.py(0.7)), blue, 5));   // the disk away from the segment
  CHECK(near(img.at(L.px(0.7), L.py(0.5)), magenta, 5));
  CHECK(is_white(img.at(L.px(0.15), L.py(0.6))));
}

TEST_CASE("consecutive disks of different colours keep their drawing order", "[field]") {
  TempDir dir;
  FieldPicture p = unit_window();
  p.disks.push_back({0.4, 0.5, 0.2, blue, {}});
  p.disks.push_back({0.6, 0.5, 0.2, red, {}});  // overlaps the blue one, drawn later
  p.disks.push_back({0.9, 0.9, 0.05, blue, {}});
  const std::string path = dir.file("order.png");
  write_field_png(p, path, 600);
  const Image img = read_png(path);
  const FieldLayout L = field_layout(p, 600);
  CHECK(near(img.at(L.px(0.5), L.py(0.5)), red, 5));
  CHECK(near(img.at(L.px(0.3), L.py(0.5)), blue, 5));
  CHECK(near(img.at(L.px(0.9), L.py(0.9)), blue, 5));
}

TEST_CASE("a colorbar shows both ends of viridis to the right of the window", "[field]") {
  TempDir dir;
  FieldPicture p = unit_window();
  const FieldLayout plain = field_layout(p, 900);
  p.colorbar = ColorBar{"contact force (N)", 0, 250};
  p.legend = {{"intact bond", rgb(0x444444)}, {"broken bond", red}};
  const FieldLayout L = field_layout(p, 900);
  CHECK(L.window.w < plain.window.w - 50);
  const std::string path = dir.file("colorbar.png");
  write_field_png(p, path, 900);
  const Image img = read_png(path);
  auto right = [&](Color c) {
    return any_in(img, L.window.right() + 2, 0, img.width, img.height, [&c](const Rgb& q) { return near(q, c, 6); });
  };
  CHECK(right(viridis(0.0)));
  CHECK(right(viridis(1.0)));
  CHECK(right(red));  // legend swatch
  CHECK(p.colorbar->color(250).g == Approx(viridis(1).g));
  CHECK(p.colorbar->color(125).g == Approx(viridis(0.5).g));
}

TEST_CASE("things outside the window are not drawn", "[field]") {
  TempDir dir;
  FieldPicture p = unit_window();
  p.disks.push_back({5.0, 0.5, 0.3, blue, {}});
  p.segments.push_back({-1e9, -1e9, -2e9, 5e9, 10.0, red});  // huge, never on screen
  p.markers.push_back({0.5, 1e12, 9.0, red});
  const std::string path = dir.file("outside.png");
  write_field_png(p, path, 600);
  const Image img = read_png(path);
  auto coloured = [](const Rgb& q) { return q.r != q.g || q.g != q.b; };  // anything not grey
  CHECK_FALSE(any_in(img, 0, 0, img.width, img.height, coloured));
}

TEST_CASE("the scale bar is a round length with a metric label", "[field]") {
  CHECK(nice_scale_bar(0.012).length == Approx(0.01));
  CHECK(nice_scale_bar(0.012).label == "1 cm");
  CHECK(nice_scale_bar(0.0043).label == "2 mm");
  CHECK(nice_scale_bar(0.06).label == "5 cm");
  CHECK(nice_scale_bar(3.0).label == "2 m");
  CHECK(nice_scale_bar(7e-6).label == "5 \u00b5m");
  CHECK(nice_scale_bar(0.0).length == 0.0);
}

TEST_CASE("a field grid places panels in columns under the title", "[field]") {
  TempDir dir;
  FieldPicture a = unit_window();
  a.disks.push_back({0.5, 0.5, 0.3, blue, {}});
  FieldPicture b = a;
  b.ymax = 2;  // taller: its row is as tall as this panel
  b.disks[0].fill = red;
  const std::string path = dir.file("grid.png");
  write_field_grid_png({a, b, a}, 2, "Specimens", path, 400);
  const Image img = read_png(path);
  CHECK(img.width == 800);
  const FieldLayout La = field_layout(a, 400), Lb = field_layout(b, 400);
  CHECK(img.height > Lb.height + La.height);
  const int title_h = img.height - Lb.height - La.height;
  CHECK(near(img.at(La.px(0.5), title_h + La.py(0.5)), blue, 5));
  CHECK(near(img.at(400 + Lb.px(0.5), title_h + Lb.py(0.5)), red, 5));
  CHECK(near(img.at(La.px(0.5), title_h + Lb.height + La.py(0.5)), blue, 5));
  CHECK(is_white(img.at(400 + La.px(0.5), title_h + Lb.height + La.py(0.5))));  // no fourth panel
}

TEST_CASE("invalid windows, widths and columns throw", "[field]") {
  TempDir dir;
  const std::string path = dir.file("bad.png");
  FieldPicture p = unit_window();
  p.xmax = p.xmin;
  CHECK_THROWS_WITH(write_field_png(p, path), Contains("window"));
  p = unit_window();
  p.ymax = -1;
  CHECK_THROWS_AS(write_field_png(p, path), std::runtime_error);
  p = unit_window();
  p.xmax = NAN;
  CHECK_THROWS_AS(field_layout(p), std::runtime_error);
  CHECK_THROWS_AS(write_field_png(FieldPicture{}, path), std::runtime_error);  // window never set
  CHECK_THROWS_AS(write_field_png(unit_window(), path, 0), std::runtime_error);
  CHECK_THROWS_AS(write_field_grid_png({unit_window()}, 0, "", path), std::runtime_error);
  CHECK_FALSE(std::filesystem::exists(path));
}

TEST_CASE("writing a picture into a missing directory throws with the path", "[field]") {
  TempDir dir;
  const std::string path = dir.file("missing/picture.png");
  CHECK_THROWS_WITH(write_field_png(unit_window(), path), Contains(path));
  CHECK_THROWS_WITH(write_field_grid_png({unit_window()}, 1, "t", path), Contains(path));
}

// A paper-scale scene is drawn whole (its speed is not a test's business: the time to write the
// field pictures is part of the run's wall time in the database).
TEST_CASE("30000 disks and 60000 segments of a paper-scale scene are drawn into one complete PNG", "[field]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  FieldPicture p;
  p.xmin = 0;
  p.xmax = 0.05;
  p.ymin = 0;
  p.ymax = 0.1;
  for (int k = 0; k < 30000; ++k)
    p.disks.push_back({0.05 * u(rng), 0.1 * u(rng), 2e-4 + 2e-4 * u(rng), viridis(u(rng)), rgb(0x333333)});
  for (int k = 0; k < 60000; ++k) {
    const double x = 0.05 * u(rng), y = 0.1 * u(rng);
    p.segments.push_back({x, y, x + 6e-4 * (u(rng) - 0.5), y + 6e-4 * (u(rng) - 0.5), 0.5 + 2 * u(rng),
                          k % 2 ? rgb(0x222222) : red});
  }
  TempDir dir;
  write_field_png(p, dir.file("big.png"), 1200);
  const Image img = read_png(dir.file("big.png"));
  REQUIRE(img.width == 1200);
  // the disks cover much of the picture: more non-white pixels than white ones in the middle row
  int coloured = 0;
  for (int x = 0; x < img.width; ++x) coloured += is_white(img.at(x, img.height / 2)) ? 0 : 1;
  CHECK(coloured > img.width / 2);
}

TEST_CASE("a title too long for the picture goes on two lines, clear of the edges", "[field][title]") {
  TempDir dir;
  FieldPicture p = unit_window();
  p.disks.push_back({0.5, 0.5, 0.3, blue, {}});
  p.title = "alpha = 20%, seed 1, end: force chains (1234 of 5678 contacts, max |Fn| 12.3 N)";
  const FieldLayout one_line = [&] {
    FieldPicture q = p;
    q.title = "short";
    return field_layout(q, 400);
  }();
  const FieldLayout L = field_layout(p, 400);
  CHECK(L.window.y > one_line.window.y + 10);  // room for a second line
  const std::string path = dir.file("title.png");
  write_field_png(p, path, 400);
  const Image img = read_png(path);
  const auto ink = [](const Rgb& q) { return q.r < 120 && q.g < 120 && q.b < 120; };
  CHECK(any_in(img, 0, 0, 400, one_line.window.y - 4, ink));       // the first line
  CHECK(any_in(img, 0, one_line.window.y, 400, L.window.y - 4, ink));  // the second line
  CHECK_FALSE(any_in(img, 0, 0, 5, L.window.y - 2, ink));
  CHECK_FALSE(any_in(img, 395, 0, 400, L.window.y - 2, ink));
}

TEST_CASE("line keys show a width and a length at the picture's scale in the side column", "[field][key]") {
  TempDir dir;
  FieldPicture p = unit_window();
  p.legend.push_back({"compression", blue});
  p.line_keys.push_back({"|Fn| = 10 N", red, 6.0, 0.0});
  p.line_keys.push_back({"|s| = 1 MPa", green, 3.0, 0.1});  // a tenth of the window's width
  const FieldLayout L = field_layout(p, 600);
  const std::string path = dir.file("keys.png");
  write_field_png(p, path, 600);
  const Image img = read_png(path);
  // Both keys are right of the window, below the legend.
  CHECK(any_in(img, L.window.right() + 1, L.window.y, 600, L.window.bottom(), [](const Rgb& q) { return near(q, red); }));
  int green_left = 100000, green_right = -1, green_row = -1;
  for (int j = static_cast<int>(L.window.y); j < L.height && green_row < 0; ++j)
    for (int i = static_cast<int>(L.window.right()) + 1; i < 600; ++i)
      if (near(img.at(i, j), green, 40)) green_row = j;
  REQUIRE(green_row >= 0);
  for (int i = static_cast<int>(L.window.right()) + 1; i < 600; ++i)
    if (near(img.at(i, green_row + 1), green, 40)) {
      green_left = std::min(green_left, i);
      green_right = std::max(green_right, i);
    }
  // The length key is 0.1 world units long at the picture's scale (butt caps).
  CHECK(green_right - green_left + 1 == Approx(0.1 * L.scale).margin(2));
}
