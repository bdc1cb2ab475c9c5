#pragma once
// The two classic calibration tests of the paper (section 3.1): uniaxial compression (E,
// Poisson's ratio, UCS) and Brazilian (tensile strength), and the four macro properties of
// Table 2 they give together.
#include <cstdint>
#include <vector>

#include "core/pair_step.hpp"
#include "lab/lab_test.hpp"
#include "lab/micro_params.hpp"
#include "lab/sample.hpp"

namespace dem::lab {

struct UcsSpec {
  double width = 0.05, height = 0.10;  // m (paper: 5 cm x 10 cm)
  SizeDistribution sizes;
  double void_ratio = 0.20;
};

struct BrazilianSpec {
  double diameter = 0.05;  // m (paper: 5 cm)
  SizeDistribution sizes;
  double void_ratio = 0.20;
};

struct CurvePoint {
  double strain = 0;          // axial strain (UCS) or platen displacement / D (Brazilian)
  double stress = 0;          // axial stress (Pa, compression +); Brazilian: 2F/(pi D L)
  double lateral_strain = 0;  // UCS only (extension negative)
  FailureCounts failures;
};

struct LabOutcome {
  std::vector<CurvePoint> curve;
  std::vector<BondFailure> failures;  // every bond failure event
  double peak_stress = 0, peak_strain = 0;
  double peak_force = 0;              // mean platen force at the peak (N), read from the walls
  double crack_init_stress = 0;       // stress at the first bond failure
  double final_stress = 0;            // where the test stopped (post-peak drop)
  double locked_in_stress = 0;        // platen stress before loading (from generation), the zero of the curve
  std::int64_t particles = 0, bonds = 0, steps = 0;
  double wall_s = 0;
  std::vector<std::string> artifacts;  // snapshot files written by the hook
  double inertial_number = 0;          // strain rate * d_mean * sqrt(rho / peak stress)
  std::vector<std::string> warnings;   // e.g. loading too fast to be quasi-static
};

struct UcsResult : LabOutcome {
  double youngs_modulus = 0;  // secant at 50% of peak (Pa)
  double poisson_ratio = 0;   // -lateral/axial strain over the same range
  double ucs = 0;             // peak axial stress (Pa)
};

struct BrazilianResult : LabOutcome {
  double tensile_strength = 0;  // 2 F_peak / (pi D L) (Pa)
};

UcsResult run_ucs(const MicroParams& p, const UcsSpec& spec, const LabSettings& s, std::uint64_t seed,
                  const SnapshotHook& snapshot = {});
BrazilianResult run_brazilian(const MicroParams& p, const BrazilianSpec& spec, const LabSettings& s,
                              std::uint64_t seed, const SnapshotHook& snapshot = {});

// Table 2: what calibration fits.
struct MacroProperties {
  double youngs_modulus = 0, poisson_ratio = 0, ucs = 0, tensile_strength = 0;  // Pa, -, Pa, Pa
};

}  // namespace dem::lab
