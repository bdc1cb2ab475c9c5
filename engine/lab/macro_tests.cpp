#include "lab/macro_tests.hpp"

#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/errors.hpp"
#include "lab/platen_loading.hpp"
#include "lab/rock_scene.hpp"

namespace dem::lab {
namespace {

void require(bool ok, const std::string& field, double v, const std::string& allowed) {
  require_field(ok, "lab setting", field, v, allowed);
}

SampleSpec sample_spec(double width, double height, const SizeDistribution& sizes, double e, const MicroParams& p,
                       std::uint64_t seed) {
  SampleSpec s;
  s.width = width;
  s.height = height;
  s.sizes = sizes;
  s.void_ratio = e;
  s.density = p.density;
  s.thickness = p.thickness;
  s.seed = seed;
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Strain and lateral strain where the stress first reaches `level`, interpolated linearly
// between the two curve points around it.
CurvePoint crossing(const std::vector<CurvePoint>& c, double level) {
  CurvePoint prev;  // the unloaded start
  for (const CurvePoint& pt : c) {
    if (pt.stress >= level) {
      const double t = pt.stress > prev.stress ? (level - prev.stress) / (pt.stress - prev.stress) : 1.0;
      CurvePoint out = pt;
      out.stress = level;
      out.strain = prev.strain + t * (pt.strain - prev.strain);
      out.lateral_strain = prev.lateral_strain + t * (pt.lateral_strain - prev.lateral_strain);
      return out;
    }
    prev = pt;
  }
  throw SimulationError("the stress-strain curve never reaches " + format_number(level) + " Pa");
}

// Lateral strain as the slope of the best-fit linear x-displacement field u_x(x) over all
// particles (least squares), so that single edge particles do not decide it.
double fitted_lateral_strain(const Particles& p, const std::vector<double>& x0_by_id) {
  double sx = 0, su = 0, sxx = 0, sxu = 0;
  const double n = static_cast<double>(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double x0 = x0_by_id[static_cast<std::size_t>(p.id[k])];
    const double u = p.x[k] - x0;
    sx += x0;
    su += u;
    sxx += x0 * x0;
    sxu += x0 * u;
  }
  const double var = sxx - sx * sx / n;
  // Expansion is negative strain (compression positive, as the axial strain).
  return var > 0 ? -(sxu - sx * su / n) / var : 0.0;
}

}  // namespace

void validate(const LabSettings& s) {
  // Damped packings go unstable from 0.82 of the critical step (docs/speed-accuracy.md,
  // stability map), below the engine's own limit of 1: the lab keeps a margin.
  require(s.dt_factor > 0 && s.dt_factor <= 0.7, "dt_factor", s.dt_factor,
          "0 < dt_factor <= 0.7 (of the critical step; damped packings fail from 0.82)");
  require(s.local_damping >= 0 && s.local_damping < 1, "local_damping", s.local_damping, "0 <= damping < 1");
  require(s.loading_speed > 0 && s.loading_speed <= 10, "loading_speed", s.loading_speed, "0 < speed <= 10 m/s");
  require(s.stop_fraction > 0 && s.stop_fraction < 1, "stop_fraction", s.stop_fraction, "0 < fraction < 1");
  require(s.bond_gap >= 0 && s.bond_gap < 0.1, "bond_gap", s.bond_gap, "0 <= gap < 0.1 (of the mean diameter)");
  require(s.max_strain > 0 && s.max_strain <= 0.5, "max_strain", s.max_strain, "0 < max_strain <= 0.5");
  require(s.record_every >= 1 && s.record_every <= 100000, "record_every", s.record_every, "1 to 100000 steps");
  require(s.threads >= 0, "threads", s.threads, ">= 0 (0: all cores)");
}

UcsResult run_ucs(const MicroParams& p, const UcsSpec& spec, const LabSettings& s, std::uint64_t seed,
                  const SnapshotHook& snapshot) {
  validate(p);
  validate(s);
  const auto t0 = std::chrono::steady_clock::now();
  Sample sample = make_sample(sample_spec(spec.width, spec.height, spec.sizes, spec.void_ratio, p, seed), s.cache_dir);
  const std::vector<double> x0 = sample.particles.x;  // ids equal indices in a fresh sample
  auto sim = make_rock_simulation(std::move(sample.particles), p, s);
  UcsResult r;
  r.bonds = static_cast<std::int64_t>(sim->bond_count());
  r.wall_s = seconds_since(t0);

  // Platens on the compaction walls' lines, so the specimen starts as generated.
  PlatenScene scene = add_platens(*sim, 0.0, spec.width, 0.0, spec.height, p.contact.particle.kn);
  scene.stress = [&](double f) { return f / (spec.width * p.thickness); };
  scene.lateral_strain = [&] { return fitted_lateral_strain(sim->particles(), x0); };
  run_platen_loading(*sim, scene, s, r);
  if (snapshot) r.artifacts = snapshot(*sim, "end");

  r.ucs = r.peak_stress;
  // Eq. of MODEL-NOTES: E secant at 50% of the peak; Poisson's ratio over the same range.
  const CurvePoint half = crossing(r.curve, 0.5 * r.peak_stress);
  r.youngs_modulus = half.stress / half.strain;
  r.poisson_ratio = -half.lateral_strain / half.strain;
  return r;
}

BrazilianResult run_brazilian(const MicroParams& p, const BrazilianSpec& spec, const LabSettings& s,
                              std::uint64_t seed, const SnapshotHook& snapshot) {
  validate(p);
  validate(s);
  const auto t0 = std::chrono::steady_clock::now();
  // The disk is carved from a square sample with a margin, away from the walls' loose band.
  const double margin = 2.0 * spec.sizes.d_max();
  const double side = spec.diameter + 2 * margin;
  Sample square = make_sample(sample_spec(side, side, spec.sizes, spec.void_ratio, p, seed), s.cache_dir);
  Particles disk;
  const double c = 0.5 * side, rad = 0.5 * spec.diameter;
  double y_lo = 1e300, y_hi = -1e300;
  const Particles& q = square.particles;
  for (std::size_t k = 0; k < q.size(); ++k) {
    const double d = std::hypot(q.x[k] - c, q.y[k] - c);
    if (d + q.radius[k] > rad) continue;
    disk.add(q.x[k] - c, q.y[k] - c, q.radius[k], p.density, p.thickness);
    y_lo = std::min(y_lo, q.y[k] - c - q.radius[k]);
    y_hi = std::max(y_hi, q.y[k] - c + q.radius[k]);
  }
  auto sim = make_rock_simulation(std::move(disk), p, s);
  BrazilianResult r;
  r.bonds = static_cast<std::int64_t>(sim->bond_count());
  r.wall_s = seconds_since(t0);

  PlatenScene scene = add_platens(*sim, -rad, rad, y_lo, y_hi, p.contact.particle.kn);
  const double to_stress = 2.0 / (std::numbers::pi * spec.diameter * p.thickness);
  scene.stress = [to_stress](double f) { return to_stress * f; };  // sigma_t = 2F/(pi D L)
  run_platen_loading(*sim, scene, s, r);
  if (snapshot) r.artifacts = snapshot(*sim, "end");
  r.tensile_strength = r.peak_stress;
  return r;
}

}  // namespace dem::lab
