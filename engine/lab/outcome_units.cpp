#include "engine/lab/outcome_units.hpp"

#include "common/format.hpp"

namespace dem::lab {

const std::vector<OutcomeInfo>& outcome_catalogue() {
  static const std::vector<OutcomeInfo> c = {
      {"E", "Pa", 1e9, "GPa", "Young's modulus, chord of the axial stress-strain curve (uniaxial test)"},
      {"nu", "-", 1, "", "Poisson's ratio, lateral over axial strain on the same chord"},
      {"ucs", "Pa", 1e6, "MPa", "uniaxial compressive strength, the peak axial stress"},
      {"tensile", "Pa", 1e6, "MPa", "Brazilian tensile strength 2 F / (pi D L) at the peak force"},
      {"peak_force", "N", 1, "N", "platen force at the peak (Brazilian test)"},
      {"crack_init_stress", "Pa", 1e6, "MPa", "the test's stress at the first bond failures (crack initiation)"},
      {"peak_stress", "Pa", 1e6, "MPa", "the test's stress at its peak"},
      {"peak_displacement", "m", 1e-3, "mm", "shear displacement at the peak shear stress"},
      {"peak_strain", "-", 1, "", "axial strain at the peak (platen tests)"},
      {"final_stress", "Pa", 1e6, "MPa", "the test's stress where it stopped, after the post-peak drop"},
      {"locked_in_stress", "Pa", 1e6, "MPa", "platen stress before loading, left by sample generation (the curve's zero)"},
      {"residual_stress", "Pa", 1e6, "MPa", "mean shear stress over the last residual window, once stable"},
      {"failures_total", "bonds", 1, "", "bond failures of every type"},
      {"failures_tensile", "bonds", 1, "", "bonds failed in tension (f = 1)"},
      {"failures_compressive", "bonds", 1, "", "bonds failed in compression (f = 0)"},
      {"failures_tst", "bonds", 1, "", "bonds failed on the tension side in shear (TST)"},
      {"failures_cst", "bonds", 1, "", "bonds failed on the compression side in shear (CST)"},
      {"failures_tension_side", "bonds", 1, "", "the paper's tension-side failures: tensile + TST"},
      {"failures_compression_side", "bonds", 1, "", "the paper's compression-side failures: compressive + CST"},
      {"cst_ratio", "-", 1, "", "CST failures over all failures"},
      {"compression_side_ratio", "-", 1, "", "compression-side failures over all failures"},
      {"bridge_cst_axis_share", "-", 1, "", "share of bridge failures on the CST axis between joint tips"},
      {"bridge_share", "-", 1, "", "share of failures inside the rock bridges"},
      {"bridge_mid_start_share", "-", 1, "", "share of bridge failures that start mid-bridge"},
      {"joint_particles", "particles", 1, "", "particles of the joints"},
      {"bonds", "bonds", 1, "", "bonds installed in the sample"},
      {"inertial_number", "-", 1, "", "inertial number of the loading (quasi-static at most 1e-4)"},
      {"quasi_static", "-", 1, "", "1 if the inertial number is at most the quasi-static threshold, else 0"},
  };
  return c;
}

const OutcomeInfo* find_outcome(std::string_view name) {
  for (const auto& o : outcome_catalogue())
    if (o.name == name) return &o;
  return nullptr;
}

std::string format_outcome(std::string_view name, double value, int significant) {
  const OutcomeInfo* o = find_outcome(name);
  if (!o) return format_number(value, significant);
  const std::string number = format_number(value / o->display_scale, significant);
  return o->display_unit.empty() ? number : number + " " + o->display_unit;
}

}  // namespace dem::lab
