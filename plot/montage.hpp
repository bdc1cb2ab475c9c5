#pragma once
// Pictures already drawn (PNG files) side by side under captions and a title: the paper's
// Figs 6-9 show one field for alpha = 0, 5, 10, 20 % this way. Each picture is scaled to the
// panel width, keeping its aspect ratio; a row is as tall as its tallest picture.
#include <string>
#include <vector>

#include "plot/canvas.hpp"

namespace dem::plot {

struct MontagePanel {
  std::string caption;  // above the picture, e.g. "(a) alpha = 0 %"
  std::string png;      // the picture
};

// Throws std::runtime_error naming a PNG that cannot be read, for no panels or columns < 1, and
// when the file cannot be written.
void write_montage(const std::vector<MontagePanel>& panels, int columns, const std::string& title,
                   const std::string& path, ImageFormat format, int panel_width_px = 800);

}  // namespace dem::plot
