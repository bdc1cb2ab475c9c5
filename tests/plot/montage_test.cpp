// A montage of pictures already drawn, read back: each picture scaled into its panel under its
// caption, panels in columns under a title; PDF too; an unreadable picture named.
#include <catch2/catch.hpp>

#include <fstream>

#include "plot/canvas.hpp"
#include "plot/montage.hpp"
#include "png_reader.hpp"

using namespace dem::plot;
using namespace plot_test;
using Catch::Matchers::Contains;

namespace {
std::string solid_png(const TempDir& dir, const std::string& name, Color c, int w, int h) {
  const std::string path = dir.file(name);
  write_image(w, h, ImageFormat::png, path, [&](cairo_t* cr) {
    set_color(cr, c);
    cairo_paint(cr);
  });
  return path;
}
}  // namespace

TEST_CASE("a montage sets the pictures side by side, scaled to the panel width, under captions", "[montage]") {
  TempDir dir;
  const Color colours[4] = {rgb(0x0072B2), rgb(0xD55E00), rgb(0x009E73), rgb(0xCC79A7)};
  std::vector<MontagePanel> panels;
  for (int k = 0; k < 4; ++k)
    panels.push_back({"(" + std::string(1, static_cast<char>('a' + k)) + ") alpha = " + std::to_string(5 * k) + " %",
                      solid_png(dir, "p" + std::to_string(k) + ".png", colours[k], 1200, 600)});
  const std::string path = dir.file("montage.png");
  write_montage(panels, 2, "Fig. 9: bond breakages", path, ImageFormat::png, 400);
  const Image img = read_png(path);
  CHECK(img.width == 800);
  // Each picture 400 x 200 after scaling; the rows also hold a caption strip and there is a title.
  CHECK(img.height > 2 * 200 + 40);
  // The centre column of each panel shows its picture's colour, in reading order.
  for (int k = 0; k < 4; ++k) {
    const int col = k % 2, row = k / 2;
    // Find the picture by scanning down the panel's centre column for its colour.
    bool found = false;
    for (int y = row * img.height / 2; y < (row + 1) * img.height / 2 + 200 && y < img.height && !found; ++y)
      found = near(img.at(col * 400 + 200, y), colours[k], 3);
    INFO("panel " << k);
    CHECK(found);
  }
  // Ink of the captions above the pictures and of the title at the top.
  const auto ink = [](const Rgb& q) { return q.r < 100 && q.g < 100 && q.b < 100; };
  CHECK(any_in(img, 0, 0, 800, 40, ink));

  write_montage(panels, 2, "", dir.file("montage.pdf"), ImageFormat::pdf, 400);
  std::ifstream pdf(dir.file("montage.pdf"), std::ios::binary);
  std::string head(5, '\0');
  pdf.read(head.data(), 5);
  CHECK(head == "%PDF-");

  std::ofstream(dir.file("broken.png")) << "not a picture";
  CHECK_THROWS_WITH(write_montage({{"x", dir.file("broken.png")}}, 1, "", dir.file("m2.png"), ImageFormat::png),
                    Contains("broken.png"));
  CHECK_THROWS(write_montage({}, 1, "", dir.file("m3.png"), ImageFormat::png));
}
