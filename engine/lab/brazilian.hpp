#pragma once
// The Brazilian test of the intact rock (paper section 3.1): a disk carved from a larger
// square sample, squeezed between frictionless platens; tensile strength sigma_t = 2 F / (pi D L)
// at the peak platen force.
#include <cstdint>

#include "common/schema.hpp"
#include "engine/lab/lab_registry.hpp"
#include "engine/lab/platen_loading.hpp"
#include "engine/lab/sample.hpp"

namespace dem::lab {

struct BrazilianSpec {
  double diameter = 0.05;  // m (paper: 5 cm)
  Packing packing;
  double alpha = 0.0;  // weathering (fraction; schema field in percent)
  // 2 alpha_l: the disk is cut flat over this arc where each platen touches it (0: a round disk,
  // loaded on its top and bottom particles). ISRM's curved jaws load about 10 deg, the flattened
  // disk of Wang et al. (2004) 20-30 deg.
  double loaded_angle_deg = 0.0;
};

const schema::Schema<BrazilianSpec>& brazilian_schema();

struct BrazilianResult : PlatenOutcome {
  double tensile_strength = 0;  // 2 F_peak / (pi D L) (Pa)
};

BrazilianResult run_brazilian(const MicroParams& p, const BrazilianSpec& spec, const LabSettings& s,
                              std::uint64_t seed, const RunContext& context = {});

// The side of the square sample the disk is carved from: the diameter plus a margin of two
// D_max on each side, away from the walls' loose band.
double brazilian_square_side(const BrazilianSpec& spec);

// The disk carved from the square sample (side `side`, centred on the origin): the particles
// wholly inside the circle of the diameter and, with loaded_angle_deg = 2 alpha_l > 0, inside the
// flats at |y| = R cos(alpha_l); the lowest and highest particle surface, where the platens go.
struct CarvedDisk {
  Particles particles;
  double y_bottom = 0, y_top = 0;
};
CarvedDisk carve_disk(const Particles& square, double side, const BrazilianSpec& spec, double density);

// The registry entry "brazilian": outcomes tensile, peak_force and those of every platen test.
LabTestType brazilian_lab_test();

}  // namespace dem::lab
