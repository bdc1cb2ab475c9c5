#include "lab/rock_scene.hpp"

#include <omp.h>

namespace dem::lab {

std::unique_ptr<Simulation> make_rock_simulation(Particles particles, const MicroParams& p, const LabSettings& s,
                                                 const std::function<bool(std::int32_t, std::int32_t)>& may_bond) {
  if (s.threads > 0) omp_set_num_threads(s.threads);
  double d_mean = 0;
  for (double r : particles.radius) d_mean += 2 * r;
  d_mean /= static_cast<double>(std::max<std::size_t>(1, particles.size()));
  const std::vector<ParticleGroup> groups = particles.group;
  SimulationSettings set;
  set.dt = 1e-12;  // replaced below, once the bonds are known
  set.local_damping = s.local_damping;
  set.skin = 0.1 * d_mean;
  set.thickness = p.thickness;
  auto sim = std::make_unique<Simulation>(std::move(particles), Domain::open(), RockContactLaw(p.contact, true), set);
  // Bonds at every contact between rock particles; a contact is a gap below bond_gap * d_mean
  // (docs/model.md: the frictionless packing leaves many near-contacts at tiny gaps).
  if (may_bond) {
    sim->install_bonds(s.bond_gap * d_mean, may_bond);
  } else {
    sim->install_bonds(s.bond_gap * d_mean, [&groups](std::int32_t a, std::int32_t b) {
      return groups[static_cast<std::size_t>(a)] == ParticleGroup::rock && groups[static_cast<std::size_t>(b)] == ParticleGroup::rock;
    });
  }
  sim->set_time_step(s.dt_factor * sim->critical_time_step());
  return sim;
}

}  // namespace dem::lab
