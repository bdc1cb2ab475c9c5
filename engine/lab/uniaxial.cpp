#include "engine/lab/uniaxial.hpp"

#include <chrono>
#include <cmath>

#include "common/errors.hpp"
#include "common/format.hpp"
#include "engine/lab/rock_scene.hpp"

namespace dem::lab {
namespace {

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

void check_relations(const UcsSpec& s, const std::string& where) {
  const double d = s.packing.sizes.d_mean;
  if (std::min(s.width, s.height) < 10 * d)
    throw InputError(with_context(where, "the specimen (width " + format_number(s.width) + " m, height " +
                                             format_number(s.height) + " m) must be at least 10 d_mean = " +
                                             format_number(10 * d) + " m across"));
}

}  // namespace

const schema::Schema<UcsSpec>& ucs_schema() {
  using S = UcsSpec;
  using schema::Range;
  static const schema::Schema<S> s = [] {
    std::vector<schema::Field<S>> f = {
        schema::number<S>("width", "m", Range::open_closed(0, 5), "specimen width (paper: 0.05)",
                          [](S& s) -> double& { return s.width; }),
        schema::number<S>("height", "m", Range::open_closed(0, 5), "specimen height (paper: 0.10)",
                          [](S& s) -> double& { return s.height; }),
    };
    for (auto& g : schema::Schema<S>::lift(packing_schema(), [](S& s) -> Packing& { return s.packing; }, "")) f.push_back(g);
    f.push_back(alpha_field<S>([](S& s) -> double& { return s.alpha; }));
    f.push_back(schema::choice<S, ModulusRule>(
        "modulus", "how E and nu are read off the stress-strain curve", [](S& s) -> ModulusRule& { return s.modulus; },
        {{ModulusRule::secant_50, {"secant_50", "secant from the start to 50 % of the peak (MODEL-NOTES)"}},
         {ModulusRule::tangent_50, {"tangent_50", "chord between 40 % and 60 % of the peak"}}}));
    for (auto& field : f)
      if (field.group.empty()) field.group = "test";
    return schema::Schema<S>("uniaxial test field", std::move(f));
  }();
  return s;
}

ElasticProperties elastic_properties(const std::vector<CurvePoint>& curve, double peak_stress, ModulusRule rule) {
  ElasticProperties e;
  if (rule == ModulusRule::secant_50) {
    // MODEL-NOTES: E secant at 50 % of the peak; Poisson's ratio over the same range.
    const CurvePoint half = crossing(curve, 0.5 * peak_stress);
    e.youngs_modulus = half.stress / half.strain;
    e.poisson_ratio = -half.lateral_strain / half.strain;
  } else {
    const CurvePoint a = crossing(curve, 0.4 * peak_stress), b = crossing(curve, 0.6 * peak_stress);
    const double de = b.strain - a.strain;
    e.youngs_modulus = (b.stress - a.stress) / de;
    e.poisson_ratio = -(b.lateral_strain - a.lateral_strain) / de;
  }
  return e;
}

UcsResult run_ucs(const MicroParams& p, const UcsSpec& spec, const LabSettings& s, std::uint64_t seed,
                  const RunContext& context) {
  validate(p);
  validate(s);
  ucs_schema().validate(spec, "ucs");
  check_alpha(spec.alpha, p.contact.bond.alpha_critical, "ucs");
  const auto t0 = std::chrono::steady_clock::now();
  Sample sample = make_sample(sample_spec(spec.width, spec.height, spec.packing, p.density, seed), context.cache_dir,
                              context.threads);
  const std::vector<double> x0 = sample.particles.x;  // ids equal indices in a fresh sample
  auto sim = make_rock_simulation(std::move(sample.particles), p, {spec.alpha, spec.packing.thickness, context.threads}, s);
  UcsResult r;
  if (!sample.note.empty()) r.warnings.push_back(sample.note);
  r.bonds = static_cast<std::int64_t>(sim->bond_count());
  r.wall_s = seconds_since(t0);

  // Platens on the compaction walls' lines, so the specimen starts as generated.
  PlatenScene scene = add_platens(*sim, 0.0, spec.width, 0.0, spec.height, p.contact.particle.kn);
  const double L = spec.packing.thickness;
  scene.stress = [&](double f) { return f / (spec.width * L); };
  scene.lateral_strain = [&] { return fitted_lateral_strain(sim->particles(), x0); };
  run_platen_loading(*sim, scene, s, context, r);
  if (context.snapshot) r.artifacts = context.snapshot(*sim, {"end", r.curve.empty() ? 0.0 : r.curve.back().strain});

  r.ucs = r.peak_stress;
  const ElasticProperties e = elastic_properties(r.curve, r.peak_stress, spec.modulus);
  r.youngs_modulus = e.youngs_modulus;
  r.poisson_ratio = e.poisson_ratio;
  return r;
}

LabTestType ucs_lab_test() {
  LabTestType t = make_lab_test<UcsSpec>(
      "ucs", "uniaxial compression: E, nu and UCS (paper section 3.1, Table 2)", {"strain", ""},
      {"E", "nu", "ucs", "crack_init_stress", "peak_stress", "failures_total", "failures_tension_side",
       "failures_compression_side"},
      ucs_schema(), check_relations,
      [](const UcsSpec& s) { return SpecimenScale{s.height, std::min(s.width, s.height)}; },
      [](const UcsSpec& s) { return s.alpha; },
      [](const MicroParams& p, const UcsSpec& spec, const LabSettings& lab, std::uint64_t seed, const RunContext& c) {
        const UcsResult u = run_ucs(p, spec, lab, seed, c);
        LabResult r = platen_result("ucs", u);
        r.outcomes["E"] = u.youngs_modulus;
        r.outcomes["nu"] = u.poisson_ratio;
        r.outcomes["ucs"] = u.ucs;
        Series lateral{"lateral_strain", {}, {}};
        for (const CurvePoint& pt : u.curve) {
          lateral.x.push_back(pt.strain);
          lateral.y.push_back(pt.lateral_strain);
        }
        r.series.insert(r.series.begin() + 1, std::move(lateral));
        return r;
      });
  t.key_outcomes = {"E", "nu", "ucs"};
  t.convergence_outcomes = {"E", "nu", "ucs", "crack_init_stress"};
  t.small_spec = {{"width", 0.025}, {"height", 0.05}};
  return t;
}

}  // namespace dem::lab
