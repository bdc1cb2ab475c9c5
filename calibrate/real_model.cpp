#include "calibrate/real_model.hpp"

#include <stdexcept>

namespace dem::calibrate {


namespace {

std::vector<Curve> curves_of(const lab::LabOutcome& o, bool lateral) {
  Curve stress{"stress_strain", {}, {}};
  Curve side{"lateral_strain", {}, {}};
  for (const auto& p : o.curve) {
    stress.x.push_back(p.strain);
    stress.y.push_back(p.stress);
    side.x.push_back(p.strain);
    side.y.push_back(p.lateral_strain);
  }
  std::vector<Curve> out = {stress};
  if (lateral) out.push_back(side);
  return out;
}

void common_values(const lab::LabOutcome& o, TestOutcome& out) {
  out.values["crack_init_stress"] = o.crack_init_stress;
  out.values["peak_stress"] = o.peak_stress;
  out.values["peak_strain"] = o.peak_strain;
  out.values["final_stress"] = o.final_stress;
  out.values["locked_in_stress"] = o.locked_in_stress;
  out.values["bonds"] = static_cast<double>(o.bonds);
  out.values["failures_total"] = static_cast<double>(o.failures.size());
  out.values["inertial_number"] = o.inertial_number;
  out.values["quasi_static"] = o.warnings.empty() ? 1.0 : 0.0;
  out.wall_s = o.wall_s;
  out.particles = o.particles;
  out.steps = o.steps;
}

}  // namespace


MacroModel real_macro_model(const lab::UcsSpec& ucs, const lab::LabSettings& lab_ucs,
                            const lab::BrazilianSpec& brazilian, const lab::LabSettings& lab_brazilian) {
  MacroModel m;
  m.id = "dem";
  m.run = [ucs, lab_ucs, brazilian, lab_brazilian](LabTest test, const lab::MicroParams& p, std::uint64_t seed) {
    TestOutcome out;
    const lab::LabSettings& lab = test == LabTest::uniaxial ? lab_ucs : lab_brazilian;
    out.threads = lab.threads;
    if (test == LabTest::uniaxial) {
      const lab::UcsResult r = lab::run_ucs(p, ucs, lab, seed);
      out.values = {{"E", r.youngs_modulus}, {"nu", r.poisson_ratio}, {"ucs", r.ucs}};
      common_values(r, out);
      out.curves = curves_of(r, true);
    } else {
      const lab::BrazilianResult r = lab::run_brazilian(p, brazilian, lab, seed);
      out.values = {{"tensile", r.tensile_strength}, {"peak_force", r.peak_force}};
      common_values(r, out);
      out.curves = curves_of(r, false);
    }
    return out;
  };
  return m;
}



}  // namespace dem::calibrate
