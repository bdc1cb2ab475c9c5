#include "plot/clip.hpp"

namespace dem::plot {

bool clip_segment(double& x0, double& y0, double& x1, double& y1, const Rect& r) {
  const double dx = x1 - x0, dy = y1 - y0;
  double t0 = 0.0, t1 = 1.0;
  // Each edge as p*t <= q.
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0 - r.x, r.right() - x0, y0 - r.y, r.bottom() - y0};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] < 0.0) return false;  // parallel to this edge and outside it
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0.0) {
      if (t > t1) return false;
      if (t > t0) t0 = t;
    } else {
      if (t < t0) return false;
      if (t < t1) t1 = t;
    }
  }
  const double ax = x0, ay = y0;
  if (t1 < 1.0) {
    x1 = ax + t1 * dx;
    y1 = ay + t1 * dy;
  }
  if (t0 > 0.0) {
    x0 = ax + t0 * dx;
    y0 = ay + t0 * dy;
  }
  return true;
}

}  // namespace dem::plot
