// Stability map of the explicit integration on small scenes (docs/speed-accuracy.md): the
// lightened-mass probe reproduces the direct run exactly; the failure factors of the particle
// contact alone and with bonds, undamped and with the lab's local damping 0.7; the margin of the
// default factor 0.2.
#include <catch2/catch.hpp>

#include <cmath>

#include "converge/stability.hpp"
#include "stability_scenes.hpp"

using namespace dem;
using namespace dem::converge;

namespace {
using converge_test::scene;

// Positions by persistent id.
std::vector<double> positions(const Simulation& sim) {
  const Particles& p = sim.particles();
  std::vector<double> out(2 * p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    out[2 * static_cast<std::size_t>(p.id[k])] = p.x[k];
    out[2 * static_cast<std::size_t>(p.id[k]) + 1] = p.y[k];
  }
  return out;
}
}  // namespace

TEST_CASE("lightened masses at half the step are the same motion as the true masses at the full step", "[stability]") {
  // f = 0.6 directly, and as 0.3 x 2 (masses / 4): the scale factors are powers of two, so the
  // two runs agree bit for bit in positions (velocities differ by exactly 2).
  for (const char* name : {"contact_cell", "bonded_packing"}) {
    INFO(name);
    const StabilityScene& s = scene(name);
    auto direct = prepare_probe(s, 0.7, 0.6, 1.0, 3);
    auto scaled = prepare_probe(s, 0.7, 0.3, 2.0, 3);
    CHECK(scaled->time_step() / scaled->critical_time_step() == Approx(0.6));
    direct->advance(3000);
    scaled->advance(3000);
    const auto a = positions(*direct), b = positions(*scaled);
    REQUIRE(a.size() == b.size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < a.size(); ++k) differ += a[k] != b[k];
    CHECK(differ == 0);
  }
}

TEST_CASE("particle contact alone: the two-disk cell fails near 2/sqrt(3) undamped, below 1 with damping 0.7",
          "[stability]") {
  const StabilityScene& s = scene("contact_cell");
  // Undamped: the stiffest mode (wall - disk - disk - wall in line) has omega^2 = 3 k/m, so
  // velocity Verlet fails at dt = 2/sqrt(3) sqrt(m/k) = 1.155 t_c.
  const StabilityCurve c = stability_curve(s, 0.0, {0.2, 0.5, 0.8, 1.0, 1.1, 1.2, 1.4}, 0.01);
  CHECK(c.first_unstable > 0);
  CHECK(c.failure_factor() > 1.0);  // undamped: the guard is on the safe side
  CHECK(std::fabs(c.failure_factor() - 2.0 / std::sqrt(3.0)) < 0.03);
  // With the lab's local damping the scheme fails earlier, below the guard's factor 1.
  const StabilityCurve d = stability_curve(s, 0.7, {0.2, 0.5, 0.8, 0.9, 1.0, 1.1}, 0.02);
  CHECK(d.failure_factor() < 1.0);
  CHECK(d.failure_factor() > 0.8);
  CHECK(d.margin_of(0.2) > 4.0);
}

TEST_CASE("bonded pair: stable beyond the critical step, unstable well above it", "[stability]") {
  const StabilityScene& s = scene("bonded_pair");
  CHECK(probe_stability(s, 0.0, 0.2).stable);
  CHECK(probe_stability(s, 0.0, 1.0).stable);
  CHECK(probe_stability(s, 0.0, 1.3).stable);
  CHECK_FALSE(probe_stability(s, 0.0, 2.0).stable);
  CHECK(probe_stability(s, 0.7, 1.0).stable);
}

TEST_CASE("bonded packing (the lab's material): the default factor 0.2 has a margin above 3", "[stability]") {
  const StabilityScene& s = scene("bonded_packing");
  for (double damping : {0.0, 0.7}) {
    INFO("damping " << damping);
    const StabilityProbe p = probe_stability(s, damping, 0.2);
    CHECK(p.stable);
    CHECK(p.bond_failures == 0);
    CHECK(p.energy_growth < 1.01);
  }
  const StabilityCurve c = stability_curve(s, 0.7, {0.2, 0.6, 0.7, 0.8, 0.9, 1.0}, 0.02);
  CHECK(c.first_unstable > 0);
  CHECK(c.margin_of(0.2) > 3.0);
  CHECK(c.failure_factor() < 1.0);  // with damping 0.7 the guard's factor 1.0 is not safe
}
