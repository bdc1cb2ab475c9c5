#pragma once
// Line clipping. Cairo stores coordinates in 24.8 fixed point, so a point far off the image
// (a huge value on a fixed axis, a particle far outside the window) would wrap around and draw
// a stray line; pieces are cut to a rectangle before they reach Cairo.
#include "plot/canvas.hpp"

namespace dem::plot {

// Cuts the segment (x0,y0)-(x1,y1) to `r` in place (Liang–Barsky). Returns false, leaving the
// ends unspecified, when nothing of it lies inside. An end inside `r` is left bit-identical.
bool clip_segment(double& x0, double& y0, double& x1, double& y1, const Rect& r);

}  // namespace dem::plot
