#pragma once
// Energy accounting of a run. With linear springs and velocity Verlet the sum
// kinetic_leapfrog + stored + dissipated - external_work stays constant up to the small error of
// contacts that open or close within a step; energy_balance() returns that sum.
namespace dem {

struct EnergyLedger {
  double kinetic_translational = 0.0;  // (1/2) m v_n^2 at the current full step
  double kinetic_rotational = 0.0;     // (1/2) I w_n^2
  double kinetic_leapfrog = 0.0;       // (1/2) m v_{n-1/2} . v_{n+1/2}, translational + rotational
  double stored = 0.0;                 // springs of contacts and bonds, walls included
  double friction = 0.0;               // dissipated by Coulomb slip (particles and walls), cumulative
  double rolling = 0.0;                // dissipated by the rolling-resistance limit, cumulative
  double bond = 0.0;                   // released by bond failures and post-failure slip, cumulative
  double damping = 0.0;                // removed by local damping, cumulative
  double external_work = 0.0;          // work done on the particles by walls and applied loads, cumulative

  double kinetic() const { return kinetic_translational + kinetic_rotational; }
  double dissipated() const { return friction + rolling + bond + damping; }
  double energy_balance() const { return kinetic_leapfrog + stored + dissipated() - external_work; }
};

}  // namespace dem
