#pragma once
// Particle contact law with rolling resistance (Jiang, Yu & Harris 2005), as in MODEL-NOTES:
// linear normal spring (compression only), incremental shear spring with a Coulomb limit,
// incremental rolling spring of stiffness k_r = k_n B_p^2/12 with a moment limit F_n B_p/6,
// where B_p = beta r is the contact width and r the common radius of the pair.
// These inline pieces are shared by particle-particle and particle-wall contacts.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "common/schema.hpp"

namespace dem {

// Which radius r sets the rolling width B_p = beta_p r (docs/model.md, reading 6): Jiang et al.
// (2005) use the common radius of the pair; the mean and the smaller radius are the other
// readings in use.
enum class RollingRadius : std::int64_t { common = 0, mean = 1, smaller = 2 };

struct ParticleContactParams {
  double kn = 3.0e8;  // normal stiffness k_n (N/m), Table 1
  double ks = 1.2e8;  // shear stiffness k_s (N/m), Table 1
  double mu = 1.0;    // friction coefficient mu_p, Table 1
  double beta = 1.5;  // anti-rotation coefficient beta_p, Table 1 (0 switches rolling off)
  RollingRadius rolling_radius = RollingRadius::common;
};

// The fields as users write them: kn, ks, friction, rolling_coefficient, rolling_radius.
const schema::Schema<ParticleContactParams>& particle_contact_schema();

// Checks every field against the schema (InputError naming the field as written and its range).
void validate(const ParticleContactParams& p, std::string_view where = "particle contact");

// Common radius r = D/2 with D = 2 D1 D2/(D1 + D2).
inline double common_radius(double r1, double r2) { return 2.0 * r1 * r2 / (r1 + r2); }

// The radius r of B_p = beta_p r for a pair of radii r1, r2 under the chosen reading.
// All three are computed and one selected: a branch on the rule (a chain of ternaries on it, or
// std::min) made GCC 12 leave the rock pair loop that inlines this scalar.
inline double rolling_radius(RollingRadius rule, double r1, double r2) {
  const double common = common_radius(r1, r2);
  const double mean = 0.5 * (r1 + r2);
  const double smaller = r1 < r2 ? r1 : r2;
  const bool is_mean = rule == RollingRadius::mean, is_smaller = rule == RollingRadius::smaller;
  return is_mean ? mean : is_smaller ? smaller : common;
}

// Rotational stiffness of a contact at a particle of radius r: the shear spring at lever r plus
// the rolling spring k_n B_p^2/12 of width B_p = beta rc (critical time step, MODEL-NOTES).
inline double rotational_stiffness(const ParticleContactParams& c, double r, double rc) {
  const double width = c.beta * rc;
  return c.ks * r * r + c.kn * width * width / 12.0;
}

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
