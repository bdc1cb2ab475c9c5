#include "lab/direct_shear.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "converge/quasi_static.hpp"
#include "core/errors.hpp"
#include "lab/echelon_joints.hpp"
#include "lab/platen_loading.hpp"
#include "lab/rock_scene.hpp"

namespace dem::lab {
namespace {

void require(bool ok, const std::string& field, double v, const std::string& allowed) {
  require_field(ok, "direct shear", field, v, allowed);
}

// The walls of the split shear box (docs/study.md has the picture): #1 top (servo on the
// normal stress), #4 bottom (fixed), #2 left side of the upper half and #3 right side of the
// lower half, which move towards each other. All frictionless, so that the shear force
// passes through the rock and the normal walls carry only normal load.
struct ShearBox {
  std::size_t top, bottom, upper, lower;  // #1, #4, and the side walls #2, #3 that shear
};

ShearBox add_shear_box(Simulation& sim, const DirectShearSpec& spec, const MicroParams& p, double max_speed) {
  const double w = spec.width, h = spec.height;
  const Vec2 inside(0.5 * w, 0.5 * h);
  const ParticleContactParams contact{p.contact.particle.kn, p.contact.particle.ks, 0.0, 0.0};
  auto wall = [&](const char* name, Vec2 a, Vec2 b) {
    Wall wl = make_wall(name, a, b, inside);
    wl.contact = contact;
    return wl;
  };
  ShearBox box;
  Wall top = wall("#1 top", {-0.25 * w, h}, {1.25 * w, h});
  top.servo = WallServo{spec.normal_stress, w, max_speed, 0.5};
  box.top = sim.add_wall(top);
  // The side walls push the halves: #2 behind the upper half, #3 behind the lower half.
  const double upper_x = spec.shear_sense > 0 ? 0.0 : w;
  box.upper = sim.add_wall(wall(spec.shear_sense > 0 ? "#2 upper left" : "#2 upper right", {upper_x, 0.5 * h},
                                {upper_x, 1.5 * h}));
  box.lower = sim.add_wall(wall(spec.shear_sense > 0 ? "#3 lower right" : "#3 lower left", {w - upper_x, -0.5 * h},
                                {w - upper_x, 0.5 * h}));
  box.bottom = sim.add_wall(wall("#4 bottom", {-0.25 * w, 0}, {1.25 * w, 0}));
  return box;
}

double mean_over(const std::vector<ShearPoint>& c, double from, double to) {
  double sum = 0;
  int n = 0;
  for (const ShearPoint& pt : c)
    if (pt.displacement > from && pt.displacement <= to) {
      sum += pt.shear_stress;
      ++n;
    }
  return n > 0 ? sum / n : NAN;
}

}  // namespace

void validate(const DirectShearSpec& s) {
  require(s.width > 0, "width", s.width, "> 0 m");
  require(s.height > 0, "height", s.height, "> 0 m");
  require(s.alpha >= 0 && s.alpha < 1, "alpha", s.alpha, "0 <= alpha < alpha_cri (fraction)");
  require(s.normal_stress > 0 && s.normal_stress <= 100e6, "normal_stress", s.normal_stress, "0 < stress <= 100e6 Pa");
  require(s.joint_count >= 0 && s.joint_count <= 50, "joint_count", s.joint_count, "0 to 50");
  require(s.joint_inclination_deg > -90 && s.joint_inclination_deg < 90, "joint_inclination_deg",
          s.joint_inclination_deg, "-90 < i < 90 degrees");
  require(s.joint_length > 0 && s.joint_length < s.width, "joint_length", s.joint_length, "0 < l < width m");
  require(s.continuity > 0 && s.continuity <= 10, "continuity", s.continuity, "0 < l/e <= 10");
  require(s.shear_sense == 1 || s.shear_sense == -1, "shear_sense", s.shear_sense,
          "+1 (upper half towards +x) or -1 (towards -x)");
  require(s.joint_thickness_dmin > 0 && s.joint_thickness_dmin <= 20, "joint_thickness_dmin", s.joint_thickness_dmin,
          "0 < thickness <= 20 minimum diameters");
  require(s.axis_band >= 0 && s.axis_band < 0.5 * s.height, "axis_band", s.axis_band, "0 (automatic) <= band < height/2 m");
  require(s.residual_window > 0 && s.residual_window < s.width, "residual_window", s.residual_window, "0 < window < width m");
  require(s.residual_tolerance > 0 && s.residual_tolerance < 1, "residual_tolerance", s.residual_tolerance, "0 < tol < 1");
  const double spacing = s.joint_length / s.continuity;
  const double reach = 0.5 * (s.joint_count - 1) * spacing +
                       0.5 * s.joint_length * std::fabs(std::cos(s.joint_inclination_deg * M_PI / 180.0));
  require(s.joint_count == 0 || reach < 0.5 * s.width, "joint_length", s.joint_length,
          "a joint set (count, length, l/e) that fits inside the specimen width");
}

DirectShearResult run_direct_shear(const MicroParams& params, const DirectShearSpec& spec, const LabSettings& s,
                                   std::uint64_t seed, const ShearProgress& progress, const SnapshotHook& snapshot) {
  validate(spec);
  validate(s);
  MicroParams p = params;
  p.contact.bond.alpha = spec.alpha;  // Eq. 1: the weathering of this run
  validate(p);
  const auto t0 = std::chrono::steady_clock::now();

  SampleSpec ss;
  ss.width = spec.width;
  ss.height = spec.height;
  ss.sizes = spec.sizes;
  ss.void_ratio = spec.void_ratio;
  ss.density = p.density;
  ss.thickness = p.thickness;
  ss.seed = seed;
  Sample sample = make_sample(ss, s.cache_dir);

  EchelonGeometry g;
  g.centre_x = 0.5 * spec.width;
  g.axis_y = 0.5 * spec.height;
  g.count = spec.joint_count;
  g.inclination_deg = spec.joint_inclination_deg;
  g.length = spec.joint_length;
  g.spacing = spec.joint_length / spec.continuity;
  DirectShearResult r;
  r.joint_particles = static_cast<std::int64_t>(
      mark_joint_particles(sample.particles, echelon_joints(g), 0.5 * spec.joint_thickness_dmin * spec.sizes.d_min()));

  auto sim = make_rock_simulation(std::move(sample.particles), p, s);
  r.particles = static_cast<std::int64_t>(sim->particles().size());
  r.bonds = static_cast<std::int64_t>(sim->bond_count());
  const ShearBox box = add_shear_box(*sim, spec, p, 2.0 * s.loading_speed);
  const double L = p.thickness;

  // Consolidation: the servo brings the normal stress to its target before shearing.
  for (int k = 0; k < 200; ++k) {
    sim->advance(s.record_every);
    const double sn = sim->wall(box.top).normal_stress(L);
    if (std::fabs(sn - spec.normal_stress) < 0.01 * spec.normal_stress && k >= 5) break;
  }
  const double dilation0 = sim->wall(box.top).displacement.y();
  const double t_shear = sim->time();
  const std::size_t failures_before = sim->failures().size();

  const double sense = spec.shear_sense;
  sim->wall(box.upper).velocity = Vec2(0.5 * sense * s.loading_speed, 0);
  sim->wall(box.lower).velocity = Vec2(-0.5 * sense * s.loading_speed, 0);
  const double max_displacement = s.max_strain * spec.width;
  const double w = spec.residual_window;
  bool cracked = false, peak_written = false;
  while (true) {
    sim->advance(s.record_every);
    const Wall& a = sim->wall(box.upper);
    const Wall& b = sim->wall(box.lower);
    ShearPoint pt;
    pt.displacement = sense * (a.displacement.x() - b.displacement.x());
    pt.shear_stress = 0.5 * (a.normal_force() + b.normal_force()) / (spec.width * L);
    pt.normal_stress = sim->wall(box.top).normal_stress(L);
    pt.dilation = sim->wall(box.top).displacement.y() - dilation0;
    pt.failures = failure_counts(*sim);
    r.curve.push_back(pt);
    if (progress) progress(pt);
    if (!cracked && pt.failures.total() > 0) {
      cracked = true;
      r.crack_init_stress = pt.shear_stress;
    }
    if (pt.shear_stress > r.peak_stress) {
      r.peak_stress = pt.shear_stress;
      r.peak_displacement = pt.displacement;
    }
    const bool past_peak = cracked && pt.displacement > r.peak_displacement;
    if (past_peak && !peak_written && pt.shear_stress < 0.97 * r.peak_stress && snapshot) {
      auto paths = snapshot(*sim, "peak");
      r.artifacts.insert(r.artifacts.end(), paths.begin(), paths.end());
      peak_written = true;
    }
    // Residual stage: past the peak, the mean stress of the last window of displacement is
    // within the tolerance of the window before it.
    if (past_peak && pt.displacement >= r.peak_displacement + 2 * w) {
      const double recent = mean_over(r.curve, pt.displacement - w, pt.displacement);
      const double before = mean_over(r.curve, pt.displacement - 2 * w, pt.displacement - w);
      if (std::fabs(recent - before) <= spec.residual_tolerance * r.peak_stress) {
        r.residual_stress = recent;
        break;
      }
    }
    if (pt.displacement >= max_displacement) {
      r.residual_stress = mean_over(r.curve, pt.displacement - w, pt.displacement);
      break;
    }
  }
  if (snapshot) {
    auto paths = snapshot(*sim, "end");
    r.artifacts.insert(r.artifacts.end(), paths.begin(), paths.end());
  }

  r.failures.assign(sim->failures().begin() + static_cast<std::ptrdiff_t>(failures_before), sim->failures().end());
  r.final_failures = failure_counts(*sim);
  const double band = spec.axis_band > 0 ? spec.axis_band : 5.0 * spec.sizes.d_mean;
  r.axis_band = band;
  std::int64_t on_axis = 0;
  for (const BondFailure& f : r.failures) {
    r.failure_displacement.push_back(s.loading_speed * (f.time - t_shear));
    if (std::fabs(f.y - g.axis_y) <= band) ++on_axis;
  }
  const double total = static_cast<double>(r.final_failures.total());
  r.cst_ratio = total > 0 ? static_cast<double>(r.final_failures.cst) / total : 0.0;
  r.axis_share = r.failures.empty() ? 0.0 : static_cast<double>(on_axis) / static_cast<double>(r.failures.size());
  // Quasi-static check at the peak (docs/speed-accuracy.md): shear strain rate = speed / height.
  const auto check = converge::quasi_static_warning(s.loading_speed / spec.height, spec.sizes.d_mean, p.density,
                                                    r.peak_stress);
  r.inertial_number = check.inertial_number;
  if (!check.quasi_static) r.warnings.push_back(check.message);
  r.steps = sim->step();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace dem::lab
