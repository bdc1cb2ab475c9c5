#pragma once
// Builds the simulation of a bonded rock specimen: the rock contact law with the scene's
// micro-parameters and weathering, bonds between rock particles by the bonding rule of the
// micro-parameters (MODEL-NOTES, docs/model.md reading 2), and the time step as the safety
// fraction of the critical step of the bonded packing.
#include <cstdint>
#include <functional>
#include <memory>

#include "engine/core/simulation.hpp"
#include "engine/lab/lab_test.hpp"
#include "engine/lab/micro_params.hpp"

namespace dem::lab {

struct RockSpecimen {
  double alpha = 0.0;      // dissolved bond mass ratio, a fraction (Eq. 1)
  double thickness = 1.0;  // out-of-plane length L (m)
  int threads = 1;
};

// The contact law of a rock specimen: the particle contact and bonds of the micro-parameters,
// weathered by alpha (a fraction, Eq. 1).
RockContactLaw rock_contact_law(const MicroParams& p, double alpha);

// may_bond: by persistent id; default: both particles are rock (not joint).
std::unique_ptr<Simulation> make_rock_simulation(Particles particles, const MicroParams& p, const RockSpecimen& specimen,
                                                 const LabSettings& s,
                                                 const std::function<bool(std::int32_t, std::int32_t)>& may_bond = {});

// The largest gap a bond bridges under the rule, given the sorted gaps of the candidate pairs
// (negative for overlaps), the number of rock particles and the mean diameter.
double bonding_gap(const BondingRule& rule, const std::vector<double>& sorted_gaps, std::size_t rock_particles,
                   double d_mean);

}  // namespace dem::lab
