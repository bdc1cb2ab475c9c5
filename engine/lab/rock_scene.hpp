#pragma once
// Builds the simulation of a bonded rock specimen: the rock contact law with the scene's
// micro-parameters, bonds at every contact between rock particles (MODEL-NOTES), and the
// time step as the safety fraction of the critical step of the bonded packing.
#include <functional>
#include <memory>

#include "core/simulation.hpp"
#include "lab/lab_test.hpp"
#include "lab/micro_params.hpp"

namespace dem::lab {

// may_bond: by persistent id; default: both particles are rock (not joint).
std::unique_ptr<Simulation> make_rock_simulation(Particles particles, const MicroParams& p, const LabSettings& s,
                                                 const std::function<bool(std::int32_t, std::int32_t)>& may_bond = {});


}  // namespace dem::lab
