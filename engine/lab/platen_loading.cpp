#include "lab/platen_loading.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "converge/quasi_static.hpp"
#include "core/errors.hpp"

namespace dem::lab {

namespace {
constexpr double kFailingShare = 0.01;  // of the intact bonds at the start
}  // namespace

FailureCounts failure_counts(const Simulation& sim) {
  const auto c = sim.failure_counts();
  FailureCounts f;
  f.tensile = static_cast<std::int64_t>(c[static_cast<std::size_t>(BondFailureType::tensile)]);
  f.compressive = static_cast<std::int64_t>(c[static_cast<std::size_t>(BondFailureType::compressive)]);
  f.tst = static_cast<std::int64_t>(c[static_cast<std::size_t>(BondFailureType::tst)]);
  f.cst = static_cast<std::int64_t>(c[static_cast<std::size_t>(BondFailureType::cst)]);
  return f;
}

PlatenScene add_platens(Simulation& sim, double x0, double x1, double y_bottom, double y_top, double kn) {
  const double margin = 0.5 * (x1 - x0);
  const Vec2 inside(0.5 * (x0 + x1), 0.5 * (y_bottom + y_top));
  auto platen = [&](const char* name, double y) {
    Wall w = make_wall(name, {x0 - margin, y}, {x1 + margin, y}, inside);
    w.contact = ParticleContactParams{kn, 0.4 * kn, 0.0, 0.0};  // frictionless: uniform end stress
    return sim.add_wall(w);
  };
  PlatenScene scene;
  scene.bottom = platen("bottom platen", y_bottom);
  scene.top = platen("top platen", y_top);
  scene.gauge = y_top - y_bottom;
  return scene;
}

void run_platen_loading(Simulation& sim, const PlatenScene& scene, const LabSettings& s, LabOutcome& out) {
  const auto t0 = std::chrono::steady_clock::now();
  const double dt = sim.time_step();
  sim.wall(scene.top).velocity = Vec2(0, -0.5 * s.loading_speed);
  sim.wall(scene.bottom).velocity = Vec2(0, 0.5 * s.loading_speed);
  auto mean_force = [&] { return 0.5 * (sim.wall(scene.top).normal_force() + sim.wall(scene.bottom).normal_force()); };
  auto closure = [&] { return sim.wall(scene.bottom).displacement.y() - sim.wall(scene.top).displacement.y(); };

  const double stress0 = scene.stress(mean_force());
  out.locked_in_stress = stress0;
  const std::int64_t max_steps =
      static_cast<std::int64_t>(std::ceil(s.max_strain * scene.gauge / (s.loading_speed * dt)));
  bool cracked = false;
  int below = 0;
  const double bonds = static_cast<double>(sim.bond_count());
  std::int64_t steps = 0;
  while (steps < max_steps) {
    sim.advance(s.record_every);
    steps += s.record_every;
    CurvePoint pt;
    pt.strain = closure() / scene.gauge;
    const double force = mean_force();
    pt.stress = scene.stress(force) - stress0;  // the locked-in platen stress is the zero
    pt.lateral_strain = scene.lateral_strain ? scene.lateral_strain() : 0.0;
    pt.failures = failure_counts(sim);
    out.curve.push_back(pt);
    if (!cracked && pt.failures.total() > 0) {
      cracked = true;
      out.crack_init_stress = pt.stress;
    }
    if (pt.stress > out.peak_stress) {
      out.peak_stress = pt.stress;
      out.peak_strain = pt.strain;
      out.peak_force = force;
    }
    // Past the peak: the specimen is failing (a share of its bonds broke, not a few crushed at
    // a platen) and the stress has stayed below the stop share of the peak for two points.
    const bool failing = static_cast<double>(pt.failures.total()) >= kFailingShare * static_cast<double>(bonds);
    below = failing && pt.strain > out.peak_strain && pt.stress < s.stop_fraction * out.peak_stress ? below + 1 : 0;
    if (below >= 2) break;
  }
  out.final_stress = out.curve.empty() ? 0.0 : out.curve.back().stress;
  // Quasi-static check at the peak stress (docs/speed-accuracy.md).
  const Particles& p = sim.particles();
  double d_mean = 0, mass = 0, area = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    d_mean += 2 * p.radius[k];
    mass += p.mass[k];
    area += M_PI * p.radius[k] * p.radius[k];
  }
  d_mean /= static_cast<double>(p.size());
  const auto check = converge::quasi_static_warning(s.loading_speed / scene.gauge, d_mean,
                                                    mass / (area * sim.settings().thickness), out.peak_stress);
  out.inertial_number = check.inertial_number;
  if (!check.quasi_static) out.warnings.push_back(check.message);
  out.failures = sim.failures();
  out.particles = static_cast<std::int64_t>(sim.particles().size());
  out.steps = sim.step();
  out.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace dem::lab
