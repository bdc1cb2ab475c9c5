// A head-on collision of two equal disks with the particle contact law, undamped:
// contact lasts pi sqrt(m*/k_n) (m* = m/2), the disks exchange velocities, energy is conserved.
#include <catch2/catch.hpp>

#include "test_scenes.hpp"

using namespace dem;

TEST_CASE("two equal disks colliding head-on touch for pi sqrt(m*/k_n) and exchange velocities",
          "[collision]") {
  const double r = 0.5e-3, v = 0.5, kn = 3.0e8;
  const double m = 2700.0 * std::numbers::pi * r * r;
  const double expected_duration = std::numbers::pi * std::sqrt(0.5 * m / kn);
  // Velocity Verlet errs by O((omega dt)^2) where the force kinks (contact opening and
  // closing); 1e-6 in energy needs the contact resolved in ~1000 steps.
  const double dt = 0.002 * testing::disk_time(r, kn);
  Particles p;
  p.add(0.0, 0.0, r, 2700, 1);
  p.add(2 * r + 20 * v * dt, 0.0, r, 2700, 1);  // contact closes after 10 steps
  p.vx[0] = v;
  Simulation sim(p, Domain::open(), testing::particle_law(), testing::settings(dt));
  const double e0 = sim.energy().kinetic();

  // Contact start and end from the overlap, interpolated between steps.
  auto overlap = [&] { return 2 * r - std::abs(sim.particles().x[1] - sim.particles().x[0]); };
  double t_start = -1, t_end = -1, prev = overlap(), prev_t = 0;
  while (t_end < 0 && sim.time() < 1e-3) {
    sim.advance(1);
    const double now = overlap();
    if (prev <= 0 && now > 0) t_start = prev_t + (sim.time() - prev_t) * (-prev) / (now - prev);
    if (prev > 0 && now <= 0) t_end = prev_t + (sim.time() - prev_t) * prev / (prev - now);
    prev = now;
    prev_t = sim.time();
  }
  REQUIRE(t_start > 0);
  REQUIRE(t_end > t_start);
  const double duration = t_end - t_start;
  INFO("contact duration " << duration << " s, expected " << expected_duration);
  CHECK(std::abs(duration - expected_duration) / expected_duration < 0.005);

  sim.advance(20);
  const auto& q = sim.particles();
  const auto index = q.index_of_id();
  CHECK(std::abs(q.vx[index[0]]) < 1e-3 * v);
  CHECK(std::abs(q.vx[index[1]] - v) < 1e-3 * v);
  const double e1 = sim.energy().kinetic();
  INFO("energy before " << e0 << " J, after " << e1 << " J");
  CHECK(std::abs(e1 - e0) / e0 < 1e-6);
}
