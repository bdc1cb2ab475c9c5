#pragma once
// A DEM run: particles, the contact law chosen for the scene, walls, and the time-stepping
// loop. No file or database I/O here; scenes and lab tests drive it from above.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include "engine/core/domain.hpp"
#include "engine/core/energy.hpp"
#include "engine/core/integrator.hpp"
#include "engine/core/contact_snapshot.hpp"
#include "engine/core/laws/contact_law.hpp"
#include "engine/core/pair_step.hpp"
#include "engine/core/pair_topology.hpp"
#include "engine/core/thread_split.hpp"
#include "engine/core/particles.hpp"
#include "engine/core/wall.hpp"
#include "engine/core/simulation_state.hpp"
#include "engine/core/wall_contacts.hpp"

namespace dem {

class Simulation {
 public:
  Simulation(Particles particles, Domain domain, ContactLaw law, SimulationSettings settings);
  // Resumes a saved state (state()) under its law: the next steps are bit for bit those the
  // saved simulation would have taken. state.settings.threads may differ from the saved run's.
  // InputError when the state is inconsistent (array sizes, a history of another law).
  Simulation(SimulationState state, ContactLaw law);

  // Everything the next steps depend on (simulation_state.hpp).
  SimulationState state() const;

  // Walls. Indices are stable; a removed wall stops touching particles.
  std::size_t add_wall(Wall w);
  Wall& wall(std::size_t k) { return walls_[k]; }
  const Wall& wall(std::size_t k) const { return walls_[k]; }
  std::size_t wall_index(const std::string& name) const;
  void remove_wall(std::size_t k);
  const std::vector<Wall>& walls() const { return walls_; }

  // Advances n steps. Between calls the state is at a full step: x_n, v_n, F_n.
  void advance(std::int64_t n);

  // A constant force and torque applied to a particle (by persistent id) at every step,
  // e.g. a load in a test; zero removes it.
  void set_load(std::int32_t id, Vec2 force, double torque);

  // Bonds every pair with gap <= max_gap whose particles (by persistent id) pass may_bond.
  // Requires the rock law. Re-checks the time step against the stiffer bonded contacts.
  std::size_t install_bonds(double max_gap, const std::function<bool(std::int32_t, std::int32_t)>& may_bond);

  // The gaps of the listed pairs (negative for overlaps) whose particles (by persistent id)
  // pass `filter`, smallest first: what a bonding rule chooses from.
  std::vector<double> pair_gaps(const std::function<bool(std::int32_t, std::int32_t)>& filter) const;

  // Largest stable step for the current contacts: min over particles of sqrt(m/k) and
  // sqrt(I/k_rot), with k the particle contact plus its stiffest bond (MODEL-NOTES).
  double critical_time_step() const;
  void set_time_step(double dt);
  double time_step() const { return settings_.dt; }
  void set_local_damping(double a) { settings_.local_damping = a; }

  const Particles& particles() const { return particles_; }
  Particles& mutable_particles() { return particles_; }  // for set-up only; call between steps
  const Domain& domain() const { return domain_; }
  const ContactLaw& law() const { return law_; }
  const SimulationSettings& settings() const { return settings_; }
  double time() const { return time_; }
  std::int64_t step() const { return step_; }
  std::int64_t rebuilds() const { return rebuilds_; }

  EnergyLedger energy() const;
  std::size_t contact_count() const;  // particle pairs in contact (overlap > 0)
  std::size_t bond_count(BondState s = BondState::intact) const;
  // How close the most loaded intact bond is to failure (bond_utilisation; 0 without bonds).
  double max_bond_utilisation() const;
  const std::vector<BondFailure>& failures() const { return failures_; }
  std::array<std::size_t, 5> failure_counts() const;  // indexed by BondFailureType

  // Every pair that touches or is bonded.
  std::vector<ContactSnapshot> contacts() const;

 private:
  void setup();
  void rebuild();
  double persisting_gap() const;  // the largest gap of a pair whose history must persist
  void evaluate_forces(bool update_history);
  void apply_external_forces(bool update_history);
  void compute_pair_forces(bool update_history);
  void merge_tallies();
  void run_pass(PassMode mode);
  void fused_step();
  void after_drift(double max_displacement_sq);
  PassInputs pass_inputs();
  bool pair_moments() const;
  void move_walls();
  void health_check();
  template <class F>
  decltype(auto) with_law(F&& f);
  template <class F>
  decltype(auto) with_law(F&& f) const;
  void check_time_step() const;
  PairStepInput pair_input(bool update_history) const;

  Particles particles_;
  Domain domain_;
  ContactLaw law_;
  SimulationSettings settings_;
  std::vector<Wall> walls_;
  std::vector<bool> wall_active_;

  // Pair state: topology, per-law history, per-pair forces.
  PairTopology pairs_;
  PairHistory history_;
  PairTopology spare_pairs_;                              // buffers of the next rebuild
  PairHistory spare_history_;
  PairForces pair_forces_;
  WallContacts wall_contacts_;
  ExternalForces external_;
  KickFactors kicks_;
  // Particles are processed in fixed blocks; per-block tallies are merged in block order.
  static constexpr std::size_t kBlock = 512;
  std::vector<PairStepTally> block_tallies_;
  ThreadSplit split_;  // blocks per thread in the fused step, following each thread's speed
  std::vector<double> damping_work_;  // per particle, since the last rebuild
  std::vector<double> x_ref_, y_ref_;
  std::vector<Vec2> wall_ref_;

  bool rebuild_due_ = false;
  std::int64_t step_ = 0;
  double time_ = 0.0;
  std::int64_t rebuilds_ = 0;
  EnergyLedger ledger_;           // cumulative dissipation and work
  double last_balance_ = 0.0;
  bool have_balance_ = false;
  std::vector<BondFailure> failures_;
  std::vector<AppliedLoad> loads_;
};

}  // namespace dem
