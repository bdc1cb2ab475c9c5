#pragma once
// Velocity Verlet (LAMMPS fix nve/sphere, disc) with PFC-style local non-viscous damping.
// One pass over the particles gathers each particle's pair forces in a fixed order (as i,
// then as j), adds wall forces, applies damping, and performs the kicks and the drift that
// the caller asks for. A fused pass (final half kick of step n, then the first half kick and
// drift of step n+1) gives bitwise the same numbers as the two halves run separately.
#include <cstdint>
#include <vector>

#include "pair_topology.hpp"
#include "particles.hpp"

namespace dem {

struct IntegratorSettings {
  double dt = 0.0;
  double local_damping = 0.0;  // PFC local damping coefficient (0 = undamped)
};

// What a pass does.
struct PassMode {
  bool gather = true;   // sum pair and wall forces into the particle force arrays
  bool final = true;    // v_n = v_{n-1/2} + dt/2 F_n/m (completes a step)
  bool initial = true;  // v_{n+1/2} = v_n + dt/2 F_n/m, x_{n+1} = x_n + dt v_{n+1/2}
};

struct PassTally {
  double damping_dissipated = 0.0;     // local damping work over the step (>= 0 on average)
  double max_displacement_sq = 0.0;    // since the last neighbour rebuild (after `initial`)
};

// External forces (walls) live in ext_*; the pass reads them and resets them to zero.
struct ExternalForces {
  std::vector<double> fx, fy, torque;
  bool any = false;
  void resize(std::size_t n) {
    fx.assign(n, 0.0); fy.assign(n, 0.0); torque.assign(n, 0.0);
  }
};

PassTally particle_pass(Particles& p, const PairTopology& pairs, const PairForces& forces, bool pair_moments,
                        ExternalForces& ext, const IntegratorSettings& s, PassMode mode,
                        const std::vector<double>& x_ref, const std::vector<double>& y_ref);

}  // namespace dem
