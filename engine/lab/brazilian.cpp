#include "engine/lab/brazilian.hpp"

#include <chrono>
#include <cmath>
#include <numbers>

#include "common/errors.hpp"
#include "common/format.hpp"
#include "engine/lab/rock_scene.hpp"

namespace dem::lab {

const schema::Schema<BrazilianSpec>& brazilian_schema() {
  using S = BrazilianSpec;
  using schema::Range;
  static const schema::Schema<S> s = [] {
    std::vector<schema::Field<S>> f = {
        schema::number<S>("diameter", "m", Range::open_closed(0, 5), "disk diameter D (paper: 0.05)",
                          [](S& s) -> double& { return s.diameter; }),
    };
    f[0].group = "test";
    for (auto& g : schema::Schema<S>::lift(packing_schema(), [](S& s) -> Packing& { return s.packing; }, "")) f.push_back(g);
    f.push_back(alpha_field<S>([](S& s) -> double& { return s.alpha; }));
    f.push_back(schema::number<S>("loaded_angle_deg", "deg", Range::closed_open(0, 60),
                                  "the disk is cut flat over this arc at each platen (0: a round disk)",
                                  [](S& s) -> double& { return s.loaded_angle_deg; }));
    f.back().group = "test";
    return schema::Schema<S>("Brazilian test field", std::move(f));
  }();
  return s;
}

double brazilian_square_side(const BrazilianSpec& spec) { return spec.diameter + 4.0 * spec.packing.sizes.d_max(); }

CarvedDisk carve_disk(const Particles& square, double side, const BrazilianSpec& spec, double density) {
  CarvedDisk out;
  const double c = 0.5 * side, rad = 0.5 * spec.diameter, L = spec.packing.thickness;
  const double flat = rad * std::cos(0.5 * spec.loaded_angle_deg * std::numbers::pi / 180.0);  // half-height at the flats
  out.y_bottom = 1e300;
  out.y_top = -1e300;
  for (std::size_t k = 0; k < square.size(); ++k) {
    const double x = square.x[k] - c, y = square.y[k] - c, r = square.radius[k];
    if (std::hypot(x, y) + r > rad || std::fabs(y) + r > flat) continue;
    out.particles.add(x, y, r, density, L);
    out.y_bottom = std::min(out.y_bottom, y - r);
    out.y_top = std::max(out.y_top, y + r);
  }
  return out;
}

BrazilianResult run_brazilian(const MicroParams& p, const BrazilianSpec& spec, const LabSettings& s,
                              std::uint64_t seed, const RunContext& context) {
  validate(p);
  validate(s);
  brazilian_schema().validate(spec, "brazilian");
  check_alpha(spec.alpha, p.contact.bond.alpha_critical, "brazilian");
  const auto t0 = std::chrono::steady_clock::now();
  const double side = brazilian_square_side(spec);
  Sample square = make_sample(sample_spec(side, side, spec.packing, p.density, seed), context.cache_dir, context.threads);
  const double L = spec.packing.thickness, rad = 0.5 * spec.diameter;
  CarvedDisk carved = carve_disk(square.particles, side, spec, p.density);
  const double y_lo = carved.y_bottom, y_hi = carved.y_top;
  auto sim = make_rock_simulation(std::move(carved.particles), p, {spec.alpha, L, context.threads}, s);
  BrazilianResult r;
  if (!square.note.empty()) r.warnings.push_back(square.note);
  r.bonds = static_cast<std::int64_t>(sim->bond_count());
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  PlatenScene scene = add_platens(*sim, -rad, rad, y_lo, y_hi, p.contact.particle.kn);
  const double to_stress = 2.0 / (std::numbers::pi * spec.diameter * L);
  scene.stress = [to_stress](double f) { return to_stress * f; };  // sigma_t = 2F/(pi D L)
  run_platen_loading(*sim, scene, s, context, r);
  if (context.snapshot) r.artifacts = context.snapshot(*sim, {"end", r.curve.empty() ? 0.0 : r.curve.back().strain});
  r.tensile_strength = r.peak_stress;
  return r;
}

LabTestType brazilian_lab_test() {
  LabTestType t = make_lab_test<BrazilianSpec>(
      "brazilian", "Brazilian disk test: tensile strength 2 F / (pi D L) (paper section 3.1, Table 2)",
      {"strain", ""}, {"tensile", "peak_force", "crack_init_stress", "peak_stress", "failures_total"}, brazilian_schema(),
      [](const BrazilianSpec& s, const std::string& where) {
        if (s.diameter < 10 * s.packing.sizes.d_mean)
          throw InputError(with_context(where, "the disk (diameter " + format_number(s.diameter) +
                                                   " m) must be at least 10 d_mean = " +
                                                   format_number(10 * s.packing.sizes.d_mean) + " m across"));
      },
      [](const BrazilianSpec& s) { return SpecimenScale{s.diameter, s.diameter}; },
      [](const BrazilianSpec& s) { return s.alpha; },
      [](const MicroParams& p, const BrazilianSpec& spec, const LabSettings& lab, std::uint64_t seed,
         const RunContext& c) {
        const BrazilianResult b = run_brazilian(p, spec, lab, seed, c);
        LabResult r = platen_result("brazilian", b);
        r.outcomes["tensile"] = b.tensile_strength;
        r.outcomes["peak_force"] = b.peak_force;
        return r;
      });
  t.key_outcomes = {"tensile"};
  // Not the crack initiation: its seed scatter is 12-17 % of it (docs/speed-accuracy.md 9a).
  t.convergence_outcomes = {"tensile"};
  t.small_spec = {{"diameter", 0.025}};
  return t;
}

}  // namespace dem::lab
