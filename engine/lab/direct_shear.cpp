#include "engine/lab/direct_shear.hpp"

#include "engine/lab/curve_landmarks.hpp"
#include "engine/lab/loading_control.hpp"
#include "engine/lab/shear_stage.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <sstream>

#include "common/errors.hpp"
#include "common/format.hpp"
#include "common/schema_json.hpp"
#include "common/stable_hash.hpp"
#include "engine/lab/echelon_joints.hpp"
#include "engine/lab/platen_loading.hpp"
#include "engine/lab/quasi_static.hpp"
#include "engine/lab/rock_scene.hpp"

namespace dem::lab {
namespace {

// The shear box (docs/study.md has the picture): all walls frictionless, so that the shear force
// passes through the rock and the normal walls carry only normal load.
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

const schema::Schema<DirectShearSpec>& direct_shear_schema() {
  using S = DirectShearSpec;
  using schema::Range;
  static const schema::Schema<S> s = [] {
    std::vector<schema::Field<S>> f = {
        schema::number<S>("width", "m", Range::open_closed(0, 5), "box width (paper: 0.219)",
                          [](S& s) -> double& { return s.width; }),
        schema::number<S>("height", "m", Range::open_closed(0, 5), "box height (paper: 0.131)",
                          [](S& s) -> double& { return s.height; }),
    };
    for (auto& field : f) field.group = "test";
    for (auto& g : schema::Schema<S>::lift(packing_schema(), [](S& s) -> Packing& { return s.packing; }, "")) f.push_back(g);
    f.push_back(alpha_field<S>([](S& s) -> double& { return s.alpha; }));
    std::vector<schema::Field<S>> rest = {
        schema::number<S>("normal_stress", "Pa", Range::open_closed(0, 1e8), "constant normal stress (paper: 0.1e6)",
                          [](S& s) -> double& { return s.normal_stress; }),
        schema::integer<S>("joint_count", "-", Range::closed(0, 50), "number of echelon joints (paper: not given; 3)",
                           [](S& s) -> int& { return s.joint_count; }),
        schema::number<S>("joint_inclination_deg", "deg", Range::open(-90, 90),
                          "joint angle i from the negative x axis, clockwise positive (paper: 45)",
                          [](S& s) -> double& { return s.joint_inclination_deg; }),
        schema::number<S>("joint_length", "m", Range::open_closed(0, 5), "joint length l (paper: not given; 0.03)",
                          [](S& s) -> double& { return s.joint_length; }),
        schema::number<S>("continuity", "-", Range::open_closed(0, 10), "l / e, e the joint spacing along the shear axis (paper: 0.6)",
                          [](S& s) -> double& { return s.continuity; }),
        schema::number<S>("joint_thickness_dmin", "-", Range::open_closed(0, 20),
                          "joint layer thickness in minimum diameters (paper: 4)",
                          [](S& s) -> double& { return s.joint_thickness_dmin; }),
        schema::integer<S>("shear_sense", "-", Range::closed(-1, 1),
                           "+1: upper half sheared towards +x; -1: towards -x (major principal stress across 45 deg joints)",
                           [](S& s) -> int& { return s.shear_sense; }),
        schema::number<S>("residual_window", "m", Range::open_closed(0, 5),
                          "shear displacement over which the residual stress must be stable",
                          [](S& s) -> double& { return s.residual_window; }),
        schema::number<S>("residual_tolerance", "-", Range::open(0, 1), "relative change of the mean stress that counts as stable",
                          [](S& s) -> double& { return s.residual_tolerance; }),
        schema::added_later(
            schema::number<S>("residual_at", "m", Range::closed(0, 5),
                              "0: the residual is the first stable window past the peak; > 0: the mean over the "
                              "residual_window ending at this shear displacement, whatever the loading control",
                              [](S& s) -> double& { return s.residual_at; }),
            0.0),
    };
    for (auto& field : rest) {
      field.group = "test";
      f.push_back(std::move(field));
    }
    return schema::Schema<S>("direct shear field", std::move(f));
  }();
  return s;
}

EchelonGeometry echelon_geometry(const DirectShearSpec& s) {
  EchelonGeometry g;
  g.centre_x = 0.5 * s.width;
  g.axis_y = 0.5 * s.height;
  g.count = s.joint_count;
  g.inclination_deg = s.joint_inclination_deg;
  g.length = s.joint_length;
  g.spacing = s.joint_length / s.continuity;
  return g;
}

void validate(const DirectShearSpec& s, const std::string& where) {
  direct_shear_schema().validate(s, where);
  if (s.shear_sense == 0) throw_out_of_range(where, "shear_sense", 0.0, "+1 or -1");
  const double d_max = s.packing.sizes.d_max();
  if (std::min(s.width, s.height) < 10 * d_max)
    throw InputError(with_context(where, "the box (width " + format_number(s.width) + " m, height " +
                                             format_number(s.height) + " m) must be at least 10 D_max = " +
                                             format_number(10 * d_max) + " m across"));
  if (s.joint_count > 0) {
    const double rad = s.joint_inclination_deg * M_PI / 180.0;
    const double spacing = s.joint_length / s.continuity;
    const double span_x = (s.joint_count - 1) * spacing + s.joint_length * std::fabs(std::cos(rad));
    const double span_y = s.joint_length * std::fabs(std::sin(rad));
    if (span_x >= s.width)
      throw InputError(with_context(where, "the joints do not fit in the width: (joint_count - 1) * joint_length / continuity + "
                                           "joint_length * |cos(joint_inclination_deg)| = " +
                                               format_number(span_x) + " m must be < width = " + format_number(s.width) + " m"));
    if (span_y >= s.height)
      throw InputError(with_context(where, "the joints do not fit in the height: joint_length * |sin(joint_inclination_deg)| = " +
                                               format_number(span_y) + " m must be < height = " + format_number(s.height) + " m"));
  }
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The inputs a checkpoint belongs to.
std::string fingerprint(const MicroParams& p, const DirectShearSpec& spec, const LabSettings& s, std::uint64_t seed) {
  return stable_hash(to_json(p).dump() + schema::to_json(direct_shear_schema(), spec).dump() +
                     schema::to_json(lab_settings_schema(), s).dump() + std::to_string(seed));
}

// The specimen in its box, consolidated under the normal stress: the stage at the start of shear.
ShearStage consolidated_stage(const MicroParams& p, const DirectShearSpec& spec, const LabSettings& s, std::uint64_t seed,
                              const RunContext& context, const std::vector<JointSegment>& joints) {
  Sample sample = make_sample(sample_spec(spec.width, spec.height, spec.packing, p.density, seed), context.cache_dir,
                              context.threads);
  ShearStage st;
  DirectShearResult& r = st.result;
  if (!sample.note.empty()) r.warnings.push_back(sample.note);
  r.joint_particles = static_cast<std::int64_t>(
      mark_joint_particles(sample.particles, joints, 0.5 * spec.joint_thickness_dmin * spec.packing.sizes.d_min()));
  const double L = spec.packing.thickness;
  st.sim = make_rock_simulation(std::move(sample.particles), p, {spec.alpha, L, context.threads}, s);
  Simulation& sim = *st.sim;
  r.particles = static_cast<std::int64_t>(sim.particles().size());
  r.bonds = static_cast<std::int64_t>(sim.bond_count());
  st.box = add_shear_box(sim, spec, p, 2.0 * s.loading_speed);

  // Consolidation: the servo brings the normal stress to its target before shearing.
  for (int k = 0; k < 200; ++k) {
    sim.advance(s.record_every);
    const double sn = sim.wall(st.box.top).normal_stress(L);
    if (std::fabs(sn - spec.normal_stress) < 0.01 * spec.normal_stress && k >= 5) break;
  }
  st.dilation0 = sim.wall(st.box.top).displacement.y();
  st.failures_before = static_cast<std::int64_t>(sim.failures().size());
  st.control = LoadingController(s, st.failures_before).state();
  return st;
}

}  // namespace

DirectShearResult run_direct_shear(const MicroParams& p, const DirectShearSpec& spec, const LabSettings& s,
                                   std::uint64_t seed, const RunContext& context) {
  validate(spec);
  validate(s);
  validate(p);
  check_alpha(spec.alpha, p.contact.bond.alpha_critical, "direct shear");
  const auto t0 = std::chrono::steady_clock::now();
  const EchelonGeometry g = echelon_geometry(spec);
  const std::vector<JointSegment> joints = echelon_joints(g);
  const CheckpointHooks& checkpoint = context.checkpoint;
  const bool resumed = !checkpoint.resume.empty();
  const std::string inputs = resumed || checkpoint.offered() ? fingerprint(p, spec, s, seed) : "";
  ShearStage st = resumed ? decode_shear_stage(checkpoint.resume, inputs,
                                               rock_contact_law(p, spec.alpha), context.threads)
                          : consolidated_stage(p, spec, s, seed, context, joints);
  Simulation& sim = *st.sim;
  DirectShearResult& r = st.result;
  const ShearBox box = st.box;
  const double L = spec.packing.thickness;

  const double sense = spec.shear_sense;
  LoadingController control(s, st.failures_before);
  control.restore(st.control);
  auto move_walls = [&](double speed, double displacement) {
    sim.wall(box.upper).velocity = Vec2(0.5 * sense * speed, 0);
    sim.wall(box.lower).velocity = Vec2(-0.5 * sense * speed, 0);
    if (st.stretches.empty() || st.stretches.back().speed != speed) st.stretches.push_back({sim.time(), displacement, speed});
  };
  if (!resumed) move_walls(control.speed(), 0.0);
  if (resumed && checkpoint.resumed) checkpoint.resumed(r.curve.empty() ? 0.0 : r.curve.back().displacement, sim.step());
  const double max_displacement = s.max_strain * spec.width;
  const double w = spec.residual_window;
  CurveLandmarks& marks = st.marks;
  // A snapshot's files, each listed once (a resumed run may rewrite some of a snapshot it had
  // begun before it stopped).
  auto snapshot = [&](const SnapshotPoint& at) {
    for (auto& path : context.snapshot(sim, at))
      if (std::find(r.artifacts.begin(), r.artifacts.end(), path) == r.artifacts.end()) r.artifacts.push_back(std::move(path));
  };
  // Periodic snapshots (RunContext::snapshot_every): the next share of the strain limit due.
  const double every = context.snapshot ? context.snapshot_every : 0.0;
  while (true) {
    sim.advance(s.record_every);
    const Wall& a = sim.wall(box.upper);
    const Wall& b = sim.wall(box.lower);
    ShearPoint pt;
    pt.displacement = sense * (a.displacement.x() - b.displacement.x());
    pt.shear_stress = 0.5 * (a.normal_force() + b.normal_force()) / (spec.width * L);
    pt.normal_stress = sim.wall(box.top).normal_stress(L);
    pt.dilation = sim.wall(box.top).displacement.y() - st.dilation0;
    pt.failures = failure_counts(sim);
    r.curve.push_back(pt);
    // The stress before the first record: that of the box at the start of shearing, taken as 0.
    const double before = r.curve.size() > 1 ? r.curve[r.curve.size() - 2].shear_stress : 0.0;
    const RecordInterval interval{sim.step() - s.record_every, sim.step(), before, &sim.failures()};
    marks.add(pt.displacement, pt.shear_stress, pt.failures.total(), control.speed(), interval);
    const bool past_peak = marks.cracked && pt.displacement > marks.peak_x;
    if (past_peak && !st.peak_written && pt.shear_stress < kPostPeakShare * marks.peak_stress && context.snapshot) {
      snapshot({"peak", pt.displacement});
      st.peak_written = true;
    }
    if (every > 0 && st.next_share * every < 1.0 - 1e-9 && pt.displacement >= st.next_share * every * max_displacement) {
      char label[32];
      std::snprintf(label, sizeof label, "at_%gpct", 100.0 * every * static_cast<double>(st.next_share));
      snapshot({label, pt.displacement, true});
      while (pt.displacement >= st.next_share * every * max_displacement) ++st.next_share;
    }
    // Residual stage, at a given displacement (residual_at) or else once, past the peak, the
    // mean stress of the last window of displacement is within the tolerance of the one before.
    if (spec.residual_at > 0) {
      if (pt.displacement >= spec.residual_at) {
        r.residual_stress = mean_over(r.curve, spec.residual_at - w, spec.residual_at);
        if (!past_peak)
          r.warnings.push_back("residual_at = " + format_number(spec.residual_at) +
                               " m comes before the peak: the residual stress is not past it");
        break;
      }
    } else if (past_peak && pt.displacement >= marks.peak_x + 2 * w) {
      const double recent = mean_over(r.curve, pt.displacement - w, pt.displacement);
      const double before = mean_over(r.curve, pt.displacement - 2 * w, pt.displacement - w);
      if (std::fabs(recent - before) <= spec.residual_tolerance * marks.peak_stress) {
        r.residual_stress = recent;
        break;
      }
    }
    if (pt.displacement >= max_displacement) {
      r.residual_stress = mean_over(r.curve, pt.displacement - w, pt.displacement);
      break;
    }
    if (control.adaptive()) {
      const bool dropped = past_peak && pt.shear_stress < kPostPeakShare * marks.peak_stress;
      move_walls(next_speed(control, sim, r.curve, [](const ShearPoint& c) { return c.displacement; },
                            [](const ShearPoint& c) { return c.shear_stress; }, pt.failures.total(), dropped),
                 pt.displacement);
    }
    // Between two curve points: where a checkpoint is taken, before the progress report (which
    // throws to stop an interrupted run; a stop makes the checkpoint due).
    if (checkpoint.offered() && checkpoint.due()) {
      st.control = control.state();
      checkpoint.save(encode_shear_stage(st, inputs, st.wall_s + seconds_since(t0)));
    }
    if (context.progress) context.progress({pt.displacement, pt.shear_stress, pt.failures.total()});
  }
  if (context.snapshot) snapshot({"end", r.curve.empty() ? 0.0 : r.curve.back().displacement});

  r.failures.assign(sim.failures().begin() + static_cast<std::ptrdiff_t>(st.failures_before), sim.failures().end());
  r.final_failures = failure_counts(sim);
  std::size_t k = 0;
  for (const BondFailure& f : r.failures) {
    while (k + 1 < st.stretches.size() && st.stretches[k + 1].t0 <= f.time) ++k;
    const ShearStretch& stretch = st.stretches[k];
    r.failure_displacement.push_back(stretch.d0 + stretch.speed * (f.time - stretch.t0));
  }
  r.bridges = measure_bridges(r.failures, rock_bridges(joints), g.axis_y);
  // Quasi-static check at the peak (docs/speed-accuracy.md): shear strain rate = speed / height.
  r.crack_init_stress = marks.crack_init_stress;
  r.peak_stress = marks.peak_stress;
  r.peak_displacement = marks.peak_x;
  const auto check = quasi_static_warning(marks.peak_speed / spec.height, spec.packing.sizes.d_mean, p.density,
                                          r.peak_stress);
  r.inertial_number = check.inertial_number;
  if (!check.quasi_static) r.warnings.push_back(check.message);
  r.steps = sim.step();
  r.wall_s = st.wall_s + seconds_since(t0);
  return std::move(st.result);
}

LabResult to_lab_result(const DirectShearResult& d) {
  LabResult r;
  r.test = "direct_shear";
  r.abscissa = "shear_displacement";
  r.outcomes = {{"crack_init_stress", d.crack_init_stress},
                {"peak_stress", d.peak_stress},
                {"peak_displacement", d.peak_displacement},
                {"residual_stress", d.residual_stress},
                {"bridge_cst_axis_share", d.bridges.cst_axis_share},
                {"bridge_share", d.bridges.bridge_share},
                {"bridge_mid_start_share", d.bridges.mid_start_share},
                {"joint_particles", static_cast<double>(d.joint_particles)},
                {"bonds", static_cast<double>(d.bonds)},
                {"inertial_number", d.inertial_number},
                {"quasi_static", d.inertial_number <= kQuasiStaticInertialNumber ? 1.0 : 0.0}};
  add_failure_outcomes(d.final_failures, r);
  Series shear{"shear_stress", {}, {}}, normal{"normal_stress", {}, {}}, dilation{"dilation", {}, {}};
  std::vector<double> x;
  std::vector<FailureCounts> counts;
  for (const ShearPoint& pt : d.curve) {
    x.push_back(pt.displacement);
    shear.y.push_back(pt.shear_stress);
    normal.y.push_back(pt.normal_stress);
    dilation.y.push_back(pt.dilation);
    counts.push_back(pt.failures);
  }
  shear.x = normal.x = dilation.x = x;
  r.series = {std::move(shear), std::move(normal), std::move(dilation)};
  add_failure_series(x, counts, r);
  r.failures = d.failures;
  r.failure_x = d.failure_displacement;
  r.artifacts = d.artifacts;
  r.warnings = d.warnings;
  r.particles = d.particles;
  r.bonds = d.bonds;
  r.steps = d.steps;
  r.wall_s = d.wall_s;
  return r;
}

LabTestType direct_shear_lab_test() {
  LabTestType t = make_lab_test<DirectShearSpec>(
      "direct_shear",
      "direct shear of rock with echelon joints under constant normal stress (paper section 3.2, Figs 4-9)",
      {"shear_displacement", "m"},
      {"crack_init_stress", "peak_stress", "peak_displacement", "residual_stress", "failures_total",
       "failures_tension_side", "failures_compression_side", "compression_side_ratio", "bridge_cst_axis_share",
       "bridge_share", "bridge_mid_start_share"},
      direct_shear_schema(), [](const DirectShearSpec& s, const std::string& where) { validate(s, where); },
      [](const DirectShearSpec& s) { return SpecimenScale{s.height, std::min(s.width, s.height)}; },
      [](const DirectShearSpec& s) { return s.alpha; },
      [](const MicroParams& p, const DirectShearSpec& spec, const LabSettings& lab, std::uint64_t seed,
         const RunContext& c) {
        return to_lab_result(run_direct_shear(p, spec, lab, seed, c));
      });
  t.key_outcomes = {"peak_stress"};
  // The failures on either side of the bridges: what Figs. 7-9 count.
  t.convergence_outcomes = {"peak_stress", "crack_init_stress", "residual_stress", "failures_tension_side",
                            "failures_compression_side"};
  // The paper's box scaled by ~0.27. The residual is read at the end of the travel (3 mm), not
  // where a stable window ends the run: that place depends on the loading control studied.
  t.small_spec = {{"width", 0.06},
                  {"height", 0.036},
                  {"joint_length", 0.0082},
                  {"residual_window", 0.0011},
                  {"residual_at", 0.003}};
  // The residual stage must fit in the largest shear displacement the lab allows.
  t.check = [check = t.check](const MicroParams& p, const nlohmann::json& spec, const LabSettings& lab,
                              const std::string& where) {
    check(p, spec, lab, where);
    const double window = spec.at("residual_window").get<double>(), width = spec.at("width").get<double>();
    if (window >= lab.max_strain * width)
      throw InputError(with_context(where, "residual_window = " + format_number(window) +
                                               " m must be shorter than the largest shear displacement max_strain * width = " +
                                               format_number(lab.max_strain * width) + " m"));
    const double at = spec.value("residual_at", 0.0);
    if (at > 0 && (at < window || at > lab.max_strain * width))
      throw InputError(with_context(where, "residual_at = " + format_number(at) + " m: allowed 0, or from residual_window = " +
                                               format_number(window) + " m to max_strain * width = " +
                                               format_number(lab.max_strain * width) + " m"));
  };
  return t;
}

}  // namespace dem::lab
