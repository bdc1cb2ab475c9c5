#include "engine/lab/platen_loading.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/errors.hpp"
#include "engine/lab/curve_landmarks.hpp"
#include "engine/lab/loading_control.hpp"
#include "engine/lab/quasi_static.hpp"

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

void run_platen_loading(Simulation& sim, const PlatenScene& scene, const LabSettings& s, const RunContext& context,
                        PlatenOutcome& out) {
  const auto t0 = std::chrono::steady_clock::now();
  const double dt = sim.time_step();
  LoadingController control(s, static_cast<std::int64_t>(sim.failures().size()));
  auto move_platens = [&](double speed) {
    sim.wall(scene.top).velocity = Vec2(0, -0.5 * speed);
    sim.wall(scene.bottom).velocity = Vec2(0, 0.5 * speed);
  };
  move_platens(control.speed());
  auto mean_force = [&] { return 0.5 * (sim.wall(scene.top).normal_force() + sim.wall(scene.bottom).normal_force()); };
  auto closure = [&] { return sim.wall(scene.bottom).displacement.y() - sim.wall(scene.top).displacement.y(); };

  const double stress0 = scene.stress(mean_force());
  out.locked_in_stress = stress0;
  // The strain limit at the reference speed: no control moves slower.
  const std::int64_t max_steps =
      static_cast<std::int64_t>(std::ceil(s.max_strain * scene.gauge / (s.loading_speed * dt)));
  CurveLandmarks marks;
  int below = 0;
  const double bonds = static_cast<double>(sim.bond_count());
  std::int64_t steps = 0;
  while (steps < max_steps) {
    sim.advance(s.record_every);
    steps += s.record_every;
    CurvePoint pt;
    pt.step = sim.step();
    pt.strain = closure() / scene.gauge;
    const double force = mean_force();
    pt.stress = scene.stress(force) - stress0;  // the locked-in platen stress is the zero
    pt.lateral_strain = scene.lateral_strain ? scene.lateral_strain() : 0.0;
    pt.failures = failure_counts(sim);
    out.curve.push_back(pt);
    if (context.progress) context.progress({pt.strain, pt.stress, pt.failures.total()});
    const double before = out.curve.size() > 1 ? out.curve[out.curve.size() - 2].stress : 0.0;  // 0: the start
    const RecordInterval interval{pt.step - s.record_every, pt.step, before, &sim.failures()};
    if (marks.add(pt.strain, pt.stress, pt.failures.total(), control.speed(), interval)) out.peak_force = force;
    // Past the peak: the specimen is failing (a share of its bonds broke, not a few crushed at
    // a platen) and the stress has stayed below the stop share of the peak for two points.
    const bool failing = static_cast<double>(pt.failures.total()) >= kFailingShare * static_cast<double>(bonds);
    below = failing && pt.strain > marks.peak_x && pt.stress < s.stop_fraction * marks.peak_stress ? below + 1 : 0;
    if (below >= 2 || pt.strain >= s.max_strain) break;
    if (control.adaptive()) {
      const bool dropped = marks.cracked && pt.strain > marks.peak_x && pt.stress < kPostPeakShare * marks.peak_stress;
      move_platens(next_speed(control, sim, out.curve, [](const CurvePoint& c) { return c.strain; },
                              [](const CurvePoint& c) { return c.stress; }, pt.failures.total(), dropped));
    }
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
  out.crack_init_stress = marks.crack_init_stress;
  out.peak_stress = marks.peak_stress;
  out.peak_strain = marks.peak_x;
  const auto check = quasi_static_warning(marks.peak_speed / scene.gauge, d_mean,
                                                    mass / (area * sim.settings().thickness), out.peak_stress);
  out.inertial_number = check.inertial_number;
  if (!check.quasi_static) out.warnings.push_back(check.message);
  out.failures = sim.failures();
  out.particles = static_cast<std::int64_t>(sim.particles().size());
  out.steps = sim.step();
  out.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

LabResult platen_result(const std::string& test, const PlatenOutcome& o) {
  LabResult r;
  r.test = test;
  r.abscissa = "strain";
  r.outcomes = {{"crack_init_stress", o.crack_init_stress}, {"peak_stress", o.peak_stress},
                {"peak_strain", o.peak_strain},             {"final_stress", o.final_stress},
                {"locked_in_stress", o.locked_in_stress},   {"inertial_number", o.inertial_number},
                {"quasi_static", o.inertial_number <= kQuasiStaticInertialNumber ? 1.0 : 0.0},
                {"bonds", static_cast<double>(o.bonds)}};
  add_failure_outcomes(count_failures(o.failures), r);
  Series stress{"stress_strain", {}, {}};
  std::vector<double> x;
  std::vector<FailureCounts> counts;
  for (const CurvePoint& p : o.curve) {
    stress.x.push_back(p.strain);
    stress.y.push_back(p.stress);
    x.push_back(p.strain);
    counts.push_back(p.failures);
  }
  r.series.push_back(std::move(stress));
  add_failure_series(x, counts, r);
  r.failures = o.failures;
  // The strain at each failure: that of the first curve point recorded at or after its step.
  std::size_t k = 0;
  for (const BondFailure& f : o.failures) {
    while (k + 1 < o.curve.size() && o.curve[k].step < f.step) ++k;
    r.failure_x.push_back(o.curve.empty() ? 0.0 : o.curve[k].strain);
  }
  r.artifacts = o.artifacts;
  r.warnings = o.warnings;
  r.particles = o.particles;
  r.bonds = o.bonds;
  r.steps = o.steps;
  r.wall_s = o.wall_s;
  return r;
}

}  // namespace dem::lab
