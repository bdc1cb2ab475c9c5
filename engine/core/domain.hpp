#pragma once
// The simulation domain: an open plane, or a box periodic in x and/or y (minimum image).
namespace dem {

struct Domain {
  bool periodic_x = false;
  bool periodic_y = false;
  double xlo = 0.0, xhi = 0.0;  // periodic extent in x (used only if periodic_x)
  double ylo = 0.0, yhi = 0.0;  // periodic extent in y (used only if periodic_y)

  double length_x() const { return xhi - xlo; }
  double length_y() const { return yhi - ylo; }
  bool any_periodic() const { return periodic_x || periodic_y; }

  static Domain open() { return {}; }
  static Domain periodic_box(double xlo, double xhi, double ylo, double yhi) {
    return {true, true, xlo, xhi, ylo, yhi};
  }
};

}  // namespace dem
