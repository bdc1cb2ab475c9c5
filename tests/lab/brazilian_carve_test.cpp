// The Brazilian disk carved from its square sample: every particle wholly inside the circle;
// with a loaded angle 2 alpha_l, also inside the flats at |y| = R cos(alpha_l), so that each
// platen meets a flat of chord 2 R sin(alpha_l) instead of the top particle.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "engine/lab/brazilian.hpp"

using namespace dem::lab;

namespace {

// Disks of radius 0.4 mm on a 1 mm square lattice filling a 6 cm square.
dem::Particles lattice(double side) {
  dem::Particles p;
  for (double y = 0.5e-3; y < side; y += 1e-3)
    for (double x = 0.5e-3; x < side; x += 1e-3) p.add(x, y, 0.4e-3, 2700, 1);
  return p;
}

}  // namespace

TEST_CASE("the Brazilian disk: inside the circle, and inside the flats of the loaded angle", "[lab][brazilian]") {
  const double side = 0.06;
  const dem::Particles square = lattice(side);
  BrazilianSpec spec;  // D = 5 cm
  const double R = 0.025;
  const CarvedDisk round = carve_disk(square, side, spec, 2700);
  for (std::size_t k = 0; k < round.particles.size(); ++k)
    CHECK(std::hypot(round.particles.x[k], round.particles.y[k]) + round.particles.radius[k] <= R);
  // The lattice holds rows at y = +-24.5 mm near the top: the highest surface is 24.9 mm.
  CHECK(round.y_top == Approx(0.0249).epsilon(1e-9));
  CHECK(round.y_bottom == Approx(-0.0249).epsilon(1e-9));

  spec.loaded_angle_deg = 20;
  const CarvedDisk flat = carve_disk(square, side, spec, 2700);
  const double h = R * std::cos(10 * std::numbers::pi / 180);  // 24.62 mm
  std::size_t on_flat = 0;
  double widest = 0;
  for (std::size_t k = 0; k < flat.particles.size(); ++k) {
    const double y = flat.particles.y[k], r = flat.particles.radius[k];
    CHECK(std::fabs(y) + r <= h);
    if (y + r > flat.y_top - 1e-9) {
      ++on_flat;
      widest = std::max(widest, std::fabs(flat.particles.x[k]));
    }
  }
  CHECK(flat.y_top == Approx(0.0239).epsilon(1e-9));  // the row at 23.5 mm: 24.5 + 0.4 mm is above the flat
  CHECK(flat.particles.size() < round.particles.size());
  // The platen meets a row of particles, not one: the row at y = 23.5 mm, every x = +-0.5 ...
  // +-6.5 mm with hypot(x, 23.5 mm) + 0.4 mm <= 25 mm (|x| <= 7.27 mm): 14 particles.
  CHECK(on_flat == 14);
  CHECK(widest > 0.9 * std::sqrt(R * R - 0.0239 * 0.0239) - 1e-3);
  // The round disk's particles are those of the flattened one plus the caps.
  std::size_t caps = 0;
  for (std::size_t k = 0; k < round.particles.size(); ++k)
    if (std::fabs(round.particles.y[k]) + round.particles.radius[k] > h) ++caps;
  CHECK(round.particles.size() == flat.particles.size() + caps);
}
