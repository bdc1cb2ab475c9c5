// A disk pressed onto a wall and loaded quasi-statically (load ramped under local damping,
// then held): Coulomb sliding starts exactly at mu F_n, and the rolling resistance moment
// grows as k_r theta up to the cap F_n B/6 (B = beta * 2r at a wall).
#include <catch2/catch.hpp>

#include "test_scenes.hpp"

using namespace dem;

namespace {
constexpr double kR = 0.5e-3, kFn = 10.0, kMu = 0.5, kBeta = 1.5, kKs = 1.2e8;

Simulation disk_on_wall(double beta) {
  const double overlap = kFn / 3.0e8;  // start at the loaded equilibrium
  Particles p;
  p.add(0.0, kR - overlap, kR, 2700, 1);
  Simulation sim(p, Domain::open(), testing::particle_law(), testing::settings(0.2 * testing::disk_time(kR, 3e8), 0.7));
  Wall w = make_wall("floor", Vec2(-0.05, 0), Vec2(0.05, 0), Vec2(0, 1));
  w.contact = ParticleContactParams{3.0e8, kKs, kMu, beta};
  sim.add_wall(w);
  return sim;
}

// Raises the load on the disk from zero in 100 increments, then holds it.
void ramp_and_hold(Simulation& sim, Vec2 push, double torque, int hold_steps) {
  for (int k = 1; k <= 100; ++k) {
    const double f = k / 100.0;
    sim.set_load(0, Vec2(f * push.x(), -kFn), f * torque);
    sim.advance(300);
  }
  sim.advance(hold_steps);
}

// Slip of the contact point along the wall: x + r theta.
double slip(const Simulation& s) { return s.particles().x[0] + kR * s.particles().theta[0]; }
}  // namespace

TEST_CASE("a disk pushed along a wall sticks below mu F_n and slides above it", "[coulomb]") {
  const double ratio = GENERATE(0.9, 0.99, 1.01, 1.05);
  Simulation sim = disk_on_wall(0.0);
  const double push = ratio * kMu * kFn;
  // The push at the centre, with the torque that balances the contact's, so that the disk
  // is driven to slide rather than roll.
  ramp_and_hold(sim, Vec2(push, 0), kR * push, 5000);
  const double s1 = slip(sim);
  sim.advance(10000);
  const double s2 = slip(sim);
  const double elastic = push / kKs;  // static shear-spring stretch
  const double tangential = sim.wall(0).force.x();
  INFO("push / (mu F_n) = " << ratio << ": slip " << s1 << " then " << s2 << " m, elastic " << elastic
                            << " m, wall tangential force " << tangential << " N");
  if (ratio < 1) {
    CHECK(std::abs(s2 - s1) < 1e-3 * elastic);         // no motion while held
    CHECK(tangential == Approx(push).epsilon(1e-3));   // the contact carries the push
  } else {
    CHECK(s2 - s1 > 100 * elastic);                    // it slides on
    CHECK(tangential == Approx(kMu * kFn).epsilon(1e-9));  // at exactly the Coulomb force
  }
}

TEST_CASE("a torque below F_n B/6 turns a disk on a wall by M/k_r and no further; above it the disk rolls",
          "[rolling]") {
  const double width = kBeta * 2.0 * kR;
  const double kr = 3.0e8 * width * width / 12.0;  // k_r = k_n B^2 / 12
  const double cap = kFn * width / 6.0;            // F_n B / 6
  const double ratio = GENERATE(0.3, 0.9, 1.1);
  Simulation sim = disk_on_wall(kBeta);
  const double torque = ratio * cap;
  ramp_and_hold(sim, Vec2(0, 0), torque, 5000);
  const double theta1 = sim.particles().theta[0];
  sim.advance(10000);
  const double theta2 = sim.particles().theta[0];
  INFO("torque / cap = " << ratio << ": rotation " << theta1 << " then " << theta2 << " rad; elastic "
                         << torque / kr);
  if (ratio < 1) {
    CHECK(theta2 == Approx(torque / kr).epsilon(0.01));    // M = k_r theta
    CHECK(std::abs(theta2 - theta1) < 1e-4 * theta2);       // and it does not roll
  } else {
    CHECK(theta2 - theta1 > 10 * cap / kr);                 // it keeps rolling
  }
}
