#pragma once
// Everything a Simulation carries from one step to the next, as plain data: what a checkpoint
// saves, so that a run resumed from it continues bit for bit as if it had never stopped. The
// contact law itself is not here (it follows from the run's inputs), nor buffers that every
// step or rebuild overwrites before reading them.
#include <cstdint>
#include <vector>

#include "engine/core/domain.hpp"
#include "engine/core/energy.hpp"
#include "engine/core/integrator.hpp"
#include "engine/core/laws/contact_law.hpp"
#include "engine/core/pair_step.hpp"
#include "engine/core/pair_topology.hpp"
#include "engine/core/particles.hpp"
#include "engine/core/vec2.hpp"
#include "engine/core/wall.hpp"
#include "engine/core/wall_contacts.hpp"

namespace dem {

struct SimulationSettings {
  double dt = 0.0;               // time step (s); must not exceed the critical step
  double local_damping = 0.7;    // PFC local damping coefficient
  double skin = 0.0;             // Verlet skin (m): pairs closer than this are listed
  double thickness = 1.0;        // out-of-plane length L (m)
  int resort_every = 20;         // reorder particles by cell every this many rebuilds (0 = never)
  int health_interval = 1000;    // steps between NaN / energy-jump checks
  double energy_jump_tolerance = 0.5;  // unexplained energy gain, relative, that stops a run
  int threads = 1;               // threads of the parallel regions (results do not depend on it)
};

// A constant force and torque on a particle (by persistent id), applied at every step.
struct AppliedLoad {
  std::int32_t id = 0;
  Vec2 force{0, 0};
  double torque = 0.0;
};

struct SimulationState {
  Particles particles;  // full-step state x_n, v_n and the forces F_n of the last evaluation
  Domain domain;
  SimulationSettings settings;
  std::vector<Wall> walls;
  std::vector<std::uint8_t> wall_active;  // 1: the wall touches particles
  std::vector<Vec2> wall_ref;             // wall positions at the last rebuild
  std::vector<AppliedLoad> loads;
  // Pairs: the neighbour list, the law's history and the forces of the last evaluation.
  PairTopology pairs;
  PairHistory history;
  PairForces pair_forces;
  WallContacts wall_contacts;
  ExternalForces external;
  KickFactors kicks;
  std::vector<double> damping_work;  // per particle, since the last rebuild
  std::vector<double> x_ref, y_ref;  // positions at the last rebuild
  bool rebuild_due = false;
  std::int64_t step = 0;
  double time = 0.0;
  std::int64_t rebuilds = 0;
  EnergyLedger ledger;
  double last_balance = 0.0;
  bool have_balance = false;
  std::vector<BondFailure> failures;
};

}  // namespace dem
