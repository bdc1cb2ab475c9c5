#pragma once
// Velocity Verlet (LAMMPS fix nve/sphere, disc) with PFC-style local non-viscous damping.
// For one particle: gather its pair forces in a fixed order (as i, then as j), add wall and
// load forces, apply damping, and perform the kicks and the drift the mode asks for, in
// place. The fused step (final half kick of step n, first half kick and drift of step n+1)
// runs beside the pair loop of later particles, and gives bitwise the same numbers as the two
// halves run separately.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/core/pair_topology.hpp"
#include "engine/core/particles.hpp"

namespace dem {

struct IntegratorSettings {
  double dt = 0.0;
  double local_damping = 0.0;  // PFC local damping coefficient (0 = undamped)
};

// What a pass does.
struct PassMode {
  bool gather = true;   // sum pair and wall forces into the particle's force
  bool final = true;    // v_n = v_{n-1/2} + dt/2 F_n/m (completes a step)
  bool initial = true;  // v_{n+1/2} = v_n + dt/2 F_n/m, x_{n+1} = x_n + dt v_{n+1/2}
};

// Forces from walls and applied loads, added once and reset by the pass.
struct ExternalForces {
  std::vector<double> fx, fy, torque;
  bool any = false;
  void resize(std::size_t n) {
    fx.assign(n, 0.0); fy.assign(n, 0.0); torque.assign(n, 0.0);
  }
};

// Per-particle factors of the half kicks, as LAMMPS fix nve/sphere computes them:
// dt/2 / m and (dt/2 / 0.5) / (r^2 m) (disc inertia). Precomputed when dt or the particle
// order changes: the same values as computing them each step, without the divisions.
struct KickFactors {
  std::vector<double> velocity, spin;
  void compute(const Particles& p, double dt);
};

// The moving state of all particles, as raw arrays.
struct Kinematics {
  double* x;
  double* y;
  double* vx;
  double* vy;
  double* omega;
  double* theta;
  static Kinematics of(Particles& p) {
    return {p.x.data(), p.y.data(), p.vx.data(), p.vy.data(), p.omega.data(), p.theta.data()};
  }
};

// Everything the pass reads besides the kinematics.
struct PassInputs {
  const PairTopology* pairs;
  const PairForces* forces;
  // Raw arrays, not the vectors: a store of the pass could alias a vector's data pointer, so
  // GCC reloaded it every iteration and left the particle loop of the fused step scalar.
  double* external_fx;      // ExternalForces, reset by the pass
  double* external_fy;
  double* external_torque;
  bool any_external;
  const double* kick_velocity;  // KickFactors
  const double* kick_spin;
  const double* radius;
  const double* x_ref;      // positions at the last neighbour rebuild
  const double* y_ref;
  double* fx;               // stored total force (read when not gathering, written when needed later)
  double* fy;
  double* torque;
  double* damping_work;     // per-particle cumulative energy removed by local damping
  double dt;
  double local_damping;
};

// PFC local damping: a force -a |F| sign(v) per degree of freedom.
inline double local_damping_force(double a, double f, double v) {
  return v > 0.0 ? -a * std::fabs(f) : (v < 0.0 ? a * std::fabs(f) : 0.0);
}

// One slot of the gather: pair k's force as i, or opposite as j (stored as ~k). Negation is
// exact, so the signed sum gives the same bits as adding and subtracting.
struct SlotEntry {
  std::int32_t k;
  double sign;
  explicit SlotEntry(std::int32_t e) {
    const std::int32_t as_j = e >> 31;  // 0 as i, -1 as j
    k = e ^ as_j;
    sign = static_cast<double>(1 + 2 * as_j);
  }
};

// The pair forces on particle q summed in a fixed order (as i, then as j), and the torque
// of the shear forces, which act with the radius as lever arm on both disks (the shear force
// turns both disks the same way). Padded slots add zeros at the end, which leaves the sums
// bitwise unchanged.
template <bool kMoments>
inline void sum_pair_forces(const PassInputs& c, std::size_t q, double& fx, double& fy, double& tq) {
  const PairTopology& t = *c.pairs;
  const double* __restrict pfx = c.forces->fx.data();
  const double* __restrict pfy = c.forces->fy.data();
  const double* __restrict psh = c.forces->shear.data();
  const double* __restrict pmo = c.forces->moment.data();
  const std::int32_t* __restrict row = t.slots.data() + q * t.width;
  double sx = 0.0, sy = 0.0, ss = 0.0, sm = 0.0;
  for (std::size_t s = 0; s < t.width; ++s) {
    const SlotEntry e(row[s]);
    sx += e.sign * pfx[e.k];
    sy += e.sign * pfy[e.k];
    ss += psh[e.k];
    if constexpr (kMoments) sm += e.sign * pmo[e.k];
  }
  fx = sx;
  fy = sy;
  tq = -c.radius[q] * ss + sm;
}

// The pass for one particle after its pair forces: with kGather, (fx, fy, tq) are their sums
// and walls, loads and damping are added; without, the stored total force is used. Returns the
// squared displacement since the last rebuild (0 unless kInitial). Branch-free, so that a loop
// over particles vectorises. kDamping = false drops the damping at compile time: a vectorised
// loop if-converts the run-time test and pays for the damping of an undamped scene.
template <bool kGather, bool kFinal, bool kInitial, bool kExternal, bool kDamping = true>
inline double advance_particle(const PassInputs& c, std::size_t q, const Kinematics& s, double fx, double fy,
                               double tq) {
  const double dtfm = c.kick_velocity[q], dtirotate = c.kick_spin[q];
  double vx = s.vx[q], vy = s.vy[q], w = s.omega[q];
  if constexpr (kGather) {
    if constexpr (kExternal) {
      fx += c.external_fx[q];
      fy += c.external_fy[q];
      tq += c.external_torque[q];
      c.external_fx[q] = c.external_fy[q] = c.external_torque[q] = 0.0;
    }
    if (kDamping && c.local_damping > 0.0) {
      const double a = c.local_damping;
      const double dfx = local_damping_force(a, fx, vx);
      const double dfy = local_damping_force(a, fy, vy);
      const double dtq = local_damping_force(a, tq, w);
      fx += dfx;
      fy += dfy;
      tq += dtq;
      if constexpr (kFinal) {
        // Work of the damping force at the full-step velocity over one step.
        const double vxn = vx + dtfm * fx, vyn = vy + dtfm * fy, wn = w + dtirotate * tq;
        c.damping_work[q] -= c.dt * (dfx * vxn + dfy * vyn + dtq * wn);
      }
    }
    // A fused pass uses the force at once; it is stored only where a later pass needs it.
    if constexpr (!(kFinal && kInitial)) {
      c.fx[q] = fx;
      c.fy[q] = fy;
      c.torque[q] = tq;
    }
  } else {
    fx = c.fx[q];
    fy = c.fy[q];
    tq = c.torque[q];
  }
  if constexpr (kFinal) {
    vx += dtfm * fx;
    vy += dtfm * fy;
    w += dtirotate * tq;
  }
  double x = s.x[q], y = s.y[q], th = s.theta[q], moved = 0.0;
  if constexpr (kInitial) {
    vx += dtfm * fx;
    vy += dtfm * fy;
    x += c.dt * vx;
    y += c.dt * vy;
    w += dtirotate * tq;
    th += c.dt * w;
    const double ux = x - c.x_ref[q], uy = y - c.y_ref[q];
    moved = ux * ux + uy * uy;
  }
  s.x[q] = x;
  s.y[q] = y;
  s.vx[q] = vx;
  s.vy[q] = vy;
  s.omega[q] = w;
  s.theta[q] = th;
  return moved;
}

// One particle, in place; returns its squared displacement since the last rebuild.
template <bool kGather, bool kFinal, bool kInitial, bool kMoments, bool kExternal>
inline double integrate_particle(const PassInputs& c, std::size_t q, const Kinematics& s) {
  double fx = 0.0, fy = 0.0, tq = 0.0;
  if constexpr (kGather) sum_pair_forces<kMoments>(c, q, fx, fy, tq);
  return advance_particle<kGather, kFinal, kInitial, kExternal>(c, q, s, fx, fy, tq);
}

// A pass over particles [begin, end) in place; returns the largest squared displacement.
double integrate_range(const PassInputs& c, PassMode mode, bool pair_moments, const Kinematics& state,
                       std::size_t begin, std::size_t end);

}  // namespace dem
