#include "engine/lab/rock_scene.hpp"

#include <algorithm>
#include <cmath>

namespace dem::lab {

double bonding_gap(const BondingRule& rule, const std::vector<double>& sorted_gaps, std::size_t rock_particles,
                   double d_mean) {
  switch (rule.contacts) {
    case BondContacts::gap: return rule.gap * d_mean;
    case BondContacts::touching: return 0.0;
    case BondContacts::coordination: {
      // z = 2 N_bonds / N: the closest pairs first; ties at the threshold gap all bond.
      const auto wanted = static_cast<std::size_t>(std::llround(0.5 * rule.coordination * static_cast<double>(rock_particles)));
      if (wanted == 0 || sorted_gaps.empty()) return 0.0;
      return std::max(0.0, sorted_gaps[std::min(wanted, sorted_gaps.size()) - 1]);
    }
  }
  return rule.gap * d_mean;
}

RockContactLaw rock_contact_law(const MicroParams& p, double alpha) { return RockContactLaw(contact_params(p, alpha), true); }

std::unique_ptr<Simulation> make_rock_simulation(Particles particles, const MicroParams& p, const RockSpecimen& specimen,
                                                 const LabSettings& s,
                                                 const std::function<bool(std::int32_t, std::int32_t)>& may_bond) {
  double d_mean = 0;
  for (double r : particles.radius) d_mean += 2 * r;
  d_mean /= static_cast<double>(std::max<std::size_t>(1, particles.size()));
  const std::vector<ParticleGroup> groups = particles.group;
  const auto rock_pair = [&groups](std::int32_t a, std::int32_t b) {
    return groups[static_cast<std::size_t>(a)] == ParticleGroup::rock && groups[static_cast<std::size_t>(b)] == ParticleGroup::rock;
  };
  const std::function<bool(std::int32_t, std::int32_t)> bondable = may_bond ? may_bond : rock_pair;
  const std::size_t rock = static_cast<std::size_t>(std::count(groups.begin(), groups.end(), ParticleGroup::rock));
  SimulationSettings set;
  set.dt = 1e-12;  // replaced below, once the bonds are known
  set.local_damping = s.local_damping;
  // The pair list must reach the widest bond the rule can make: a coordination rule may bond
  // across up to 0.2 d_mean, a gap rule across bond_gap.
  const double reach = p.bonding.contacts == BondContacts::gap ? p.bonding.gap : p.bonding.contacts == BondContacts::coordination ? 0.2 : 0.0;
  set.skin = std::max(0.1, 2.0 * reach) * d_mean;
  set.thickness = specimen.thickness;
  set.threads = specimen.threads;
  auto sim = std::make_unique<Simulation>(std::move(particles), Domain::open(),
                                          rock_contact_law(p, specimen.alpha), set);
  std::vector<double> gaps;
  if (p.bonding.contacts == BondContacts::coordination) gaps = sim->pair_gaps(bondable);
  sim->install_bonds(bonding_gap(p.bonding, gaps, rock, d_mean), bondable);
  sim->set_time_step(s.dt_factor * sim->critical_time_step());
  return sim;
}

}  // namespace dem::lab
