#pragma once
// The direct shear test between two curve points: the simulation and everything the loading
// loop has gathered so far. A checkpoint saves this; a resumed run goes on from it and gives
// the bits of a run that never stopped.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/laws/contact_law.hpp"
#include "engine/core/simulation.hpp"
#include "engine/lab/curve_landmarks.hpp"
#include "engine/lab/direct_shear.hpp"
#include "engine/lab/loading_control.hpp"

namespace dem::lab {

// The walls of the split shear box (indices into the simulation's walls): #1 top (servo on the
// normal stress), #4 bottom (fixed), and the side walls #2 (upper half) and #3 (lower half).
struct ShearBox {
  std::size_t top = 0, bottom = 0, upper = 0, lower = 0;
};

// A stretch of constant shear speed: the displacement of a failure is that at its stretch's
// start plus speed x (time since then).
struct ShearStretch {
  double t0 = 0, d0 = 0, speed = 0;
};

struct ShearStage {
  std::unique_ptr<Simulation> sim;
  ShearBox box;
  DirectShearResult result;  // so far: the curve, counts, warnings, artifacts
  CurveLandmarks marks;
  LoadingController::State control;
  std::vector<ShearStretch> stretches;
  bool peak_written = false;
  std::int64_t next_share = 1;  // the next periodic snapshot: this share of snapshot_every
  double dilation0 = 0;         // top wall position at the start of shear
  std::int64_t failures_before = 0;  // bond failures before shear (consolidation)
  double wall_s = 0;            // computing time of the run before this process took it up
};

// `fingerprint` names the run's inputs (micro-parameters, spec, lab settings, seed): a stage is
// only resumed by the run that saved it. `wall_s`: the run's computing time up to this point.
std::string encode_shear_stage(const ShearStage& s, const std::string& fingerprint, double wall_s);

// The stage saved by encode_shear_stage, its simulation under `law` with `threads` threads.
// CheckpointRefused when the bytes are not such a stage, or one of other inputs.
ShearStage decode_shear_stage(std::string_view bytes, const std::string& fingerprint, ContactLaw law, int threads);

}  // namespace dem::lab
