#pragma once
// Particle contact law with rolling resistance (Jiang, Yu & Harris 2005), as in MODEL-NOTES:
// linear normal spring (compression only), incremental shear spring with a Coulomb limit,
// incremental rolling spring of stiffness k_r = k_n B_p^2/12 with a moment limit F_n B_p/6,
// where B_p = beta r is the contact width and r the common radius of the pair.
// These inline pieces are shared by particle-particle and particle-wall contacts.
#include <cmath>

namespace dem {

struct ParticleContactParams {
  double kn = 3.0e8;  // normal stiffness k_n (N/m), Table 1
  double ks = 1.2e8;  // shear stiffness k_s (N/m), Table 1
  double mu = 1.0;    // friction coefficient mu_p, Table 1
  double beta = 1.5;  // anti-rotation coefficient beta_p, Table 1 (0 switches rolling off)
};

// Checks the fields, throwing InputError with the field name and allowed range.
void validate(const ParticleContactParams& p, const char* context = "particle contact");

// Common radius r = D/2 with D = 2 D1 D2/(D1 + D2).
inline double common_radius(double r1, double r2) { return 2.0 * r1 * r2 / (r1 + r2); }

// One increment of a spring that slips at a limit: F <- F - k du, then |F| <= cap.
// `dissipated` is the energy the slip removed over the step: the trapezoidal work the
// spring did minus the change of its stored energy F^2/(2k); zero while elastic.
struct SlipSpring {
  double force;
  double dissipated;
};
inline SlipSpring slip_spring(double f_old, double k, double inv_k, double du, double cap) {
  const double trial = f_old - k * du;
  const bool slip = std::fabs(trial) > cap;
  const double f_new = slip ? std::copysign(cap, trial) : trial;
  const double released = -(0.5 * (f_old + f_new) * du + 0.5 * (f_new * f_new - f_old * f_old) * inv_k);
  return {f_new, slip ? released : 0.0};
}

// Energy stored in a spring of stiffness k carrying force F.
inline double spring_energy(double force, double inv_k) { return 0.5 * force * force * inv_k; }

}  // namespace dem
