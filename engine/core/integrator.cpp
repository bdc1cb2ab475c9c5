#include "integrator.hpp"

#include <algorithm>
#include <cmath>

namespace dem {

namespace {

constexpr std::size_t kParticleChunk = 1024;

// PFC local damping: a force -a |F| sign(v) per degree of freedom.
inline double local_damping_force(double a, double f, double v) {
  return v > 0.0 ? -a * std::fabs(f) : (v < 0.0 ? a * std::fabs(f) : 0.0);
}

template <bool kGather, bool kFinal, bool kInitial, bool kMoments, bool kExternal>
PassTally pass(Particles& p, const PairTopology& t, const PairForces& pf, ExternalForces& ext,
               const IntegratorSettings& s, const std::vector<double>& x_ref, const std::vector<double>& y_ref) {
  const std::size_t n = p.size();
  const std::size_t n_chunks = (n + kParticleChunk - 1) / kParticleChunk;
  std::vector<PassTally> tallies(n_chunks);
  const double dt = s.dt, dtf = 0.5 * s.dt, damp = s.local_damping;
  const double* __restrict pfx = pf.fx.data();
  const double* __restrict pfy = pf.fy.data();
  const double* __restrict psh = pf.shear.data();
  const double* __restrict pmo = pf.moment.data();
  const std::int32_t* __restrict ib = t.i_begin.data();
  const std::int32_t* __restrict jb = t.j_begin.data();
  const std::int32_t* __restrict jp = t.j_pairs.data();

#pragma omp parallel for schedule(static) if (n_chunks > 1)
  for (std::int64_t c = 0; c < static_cast<std::int64_t>(n_chunks); ++c) {
    PassTally tally;
    const std::size_t begin = static_cast<std::size_t>(c) * kParticleChunk;
    const std::size_t end = std::min(n, begin + kParticleChunk);
    for (std::size_t q = begin; q < end; ++q) {
      const double m = p.mass[q], r = p.radius[q];
      double fx = p.fx[q], fy = p.fy[q], tq = p.torque[q];
      if constexpr (kGather) {
        double sx = 0.0, sy = 0.0, ss = 0.0, sm = 0.0;
        for (std::int32_t k = ib[q]; k < ib[q + 1]; ++k) {
          sx += pfx[k];
          sy += pfy[k];
          ss += psh[k];
          if constexpr (kMoments) sm += pmo[k];
        }
        for (std::int32_t u = jb[q]; u < jb[q + 1]; ++u) {
          const std::int32_t k = jp[u];
          sx -= pfx[k];
          sy -= pfy[k];
          ss += psh[k];
          if constexpr (kMoments) sm -= pmo[k];
        }
        fx = sx;
        fy = sy;
        tq = -r * ss + sm;  // shear forces act with the radius as lever arm on both disks
        if constexpr (kExternal) {
          fx += ext.fx[q];
          fy += ext.fy[q];
          tq += ext.torque[q];
          ext.fx[q] = ext.fy[q] = ext.torque[q] = 0.0;
        }
        if (damp > 0.0) {
          const double dfx = local_damping_force(damp, fx, p.vx[q]);
          const double dfy = local_damping_force(damp, fy, p.vy[q]);
          const double dtq = local_damping_force(damp, tq, p.omega[q]);
          fx += dfx;
          fy += dfy;
          tq += dtq;
          if constexpr (kFinal) {
            // Work of the damping force at the full-step velocity over one step.
            const double vxn = p.vx[q] + (dtf / m) * fx, vyn = p.vy[q] + (dtf / m) * fy;
            const double wn = p.omega[q] + ((2.0 * dtf) / (r * r * m)) * tq;
            tally.damping_dissipated -= dt * (dfx * vxn + dfy * vyn + dtq * wn);
          }
        }
        p.fx[q] = fx;
        p.fy[q] = fy;
        p.torque[q] = tq;
      }
      // Same operations as LAMMPS fix nve/sphere with the disc inertia I = m r^2 / 2.
      const double dtfm = dtf / m;
      const double dtirotate = (2.0 * dtf) / (r * r * m);
      if constexpr (kFinal) {
        p.vx[q] += dtfm * fx;
        p.vy[q] += dtfm * fy;
        p.omega[q] += dtirotate * tq;
      }
      if constexpr (kInitial) {
        p.vx[q] += dtfm * fx;
        p.vy[q] += dtfm * fy;
        p.x[q] += dt * p.vx[q];
        p.y[q] += dt * p.vy[q];
        p.omega[q] += dtirotate * tq;
        p.theta[q] += dt * p.omega[q];
        const double ux = p.x[q] - x_ref[q], uy = p.y[q] - y_ref[q];
        tally.max_displacement_sq = std::max(tally.max_displacement_sq, ux * ux + uy * uy);
      }
    }
    tallies[static_cast<std::size_t>(c)] = tally;
  }
  PassTally total;
  for (const auto& t2 : tallies) {
    total.damping_dissipated += t2.damping_dissipated;
    total.max_displacement_sq = std::max(total.max_displacement_sq, t2.max_displacement_sq);
  }
  return total;
}

template <bool kMoments, bool kExternal>
PassTally dispatch_mode(Particles& p, const PairTopology& t, const PairForces& f, ExternalForces& e,
                        const IntegratorSettings& s, PassMode m, const std::vector<double>& xr,
                        const std::vector<double>& yr) {
  if (m.gather && m.final && m.initial) return pass<true, true, true, kMoments, kExternal>(p, t, f, e, s, xr, yr);
  if (m.gather && m.final) return pass<true, true, false, kMoments, kExternal>(p, t, f, e, s, xr, yr);
  if (m.gather && !m.initial) return pass<true, false, false, kMoments, kExternal>(p, t, f, e, s, xr, yr);
  if (!m.gather && m.initial && !m.final) return pass<false, false, true, kMoments, kExternal>(p, t, f, e, s, xr, yr);
  if (!m.gather && m.final && !m.initial) return pass<false, true, false, kMoments, kExternal>(p, t, f, e, s, xr, yr);
  return pass<true, false, true, kMoments, kExternal>(p, t, f, e, s, xr, yr);
}

}  // namespace

PassTally particle_pass(Particles& p, const PairTopology& pairs, const PairForces& forces, bool pair_moments,
                        ExternalForces& ext, const IntegratorSettings& s, PassMode mode,
                        const std::vector<double>& x_ref, const std::vector<double>& y_ref) {
  if (pair_moments)
    return ext.any ? dispatch_mode<true, true>(p, pairs, forces, ext, s, mode, x_ref, y_ref)
                   : dispatch_mode<true, false>(p, pairs, forces, ext, s, mode, x_ref, y_ref);
  return ext.any ? dispatch_mode<false, true>(p, pairs, forces, ext, s, mode, x_ref, y_ref)
                 : dispatch_mode<false, false>(p, pairs, forces, ext, s, mode, x_ref, y_ref);
}

}  // namespace dem
