#pragma once
// A direct shear box small enough for the lab's verification tests: 3 x 1.8 cm of 1 mm
// particles with two 6 mm echelon joints, a residual window of 0.6 mm.
#include "engine/lab/direct_shear.hpp"

namespace dem::lab::testing {

inline DirectShearSpec small_shear_box() {
  DirectShearSpec s;
  s.width = 0.03;
  s.height = 0.018;
  s.joint_count = 2;
  s.joint_length = 0.006;
  s.residual_window = 0.0006;
  return s;
}

}  // namespace dem::lab::testing
