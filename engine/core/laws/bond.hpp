#pragma once
// Bond contact law with weathering: paper Eqs. 1 to 13, read as in docs/model.md.
// Sign convention: normal force positive in compression (Eq. 2). Shear force and moment
// are signed; their magnitudes enter the envelope (Eq. 8).
#include <cstdint>

namespace dem {

// Cementing-material parameters (paper Table 1) and the model constants of section 2.
struct BondParams {
  double modulus = 8.27e6;            // E_b (Pa)
  double compressive_strength = 232.4e6;  // sigma_c (Pa)
  double tensile_strength = 16.6e6;   // sigma_t (Pa)
  double spreading_ratio = 0.15;      // sp_b = B_i / D
  double alpha = 0.0;                 // dissolved bond mass ratio (fraction, not percent)
  double alpha_critical = 0.80;       // alpha_cri
  double shear_stiffness_ratio = 1.5; // K_s^b = K_n^b / ratio
  double residual_ratio = 0.0;        // lambda of Eq. 11, in [0, 1]
};

// Checks every field and throws InputError naming the field and its allowed range.
void validate(const BondParams& p);

// 64-bit so that the vectorised pair loop reads it at the width of its doubles (see
// RockContactLaw::run).
enum class BondState : std::int64_t { none = 0, intact = 1, broken = 2 };

enum class BondFailureType : std::uint8_t { none = 0, tensile, compressive, tst, cst };
const char* to_string(BondFailureType t);

// Common diameter of a pair, D = 2 D1 D2 / (D1 + D2) (after Eq. 7).
double common_diameter(double d1, double d2);

// Eq. 1: weathered width B = B_i (1 - alpha/alpha_cri)^2.
double weathered_width(double initial_width, double alpha, double alpha_critical);

// Average bond thickness over the initial width B_i (MODEL-NOTES): the gap between two
// circular arcs averaged over |s| <= B_i/2, plus the centre gap g0 at bonding.
double average_thickness(double r1, double r2, double initial_width, double centre_gap);

// Eq. 5: K_n^b = E_b B L / H.
double bond_normal_stiffness(double modulus, double width, double thickness_h, double length_l);

// Eq. 6: R_cb = sigma_c B L (B/D)^0.52 exp(-0.65 H/B).
double bond_compressive_strength(double sigma_c, double width, double length_l, double diameter,
                                 double thickness_h);

// Eq. 7: R_tb = sigma_t B L (B/D)^0.40 exp(0.84 H/B).
double bond_tensile_strength(double sigma_t, double width, double length_l, double diameter,
                             double thickness_h);

// Stress ratio f = (R_cb - F_n^b)/(R_cb + R_tb), clipped to [0, 1]; f = 0 at the compressive
// limit and f = 1 at the tensile limit (the paper's f with tension taken positive).
double stress_ratio(double normal_force, double r_cb, double r_tb);

// The shape f [1 + 2 ln(1/f)] shared by Eqs. 9 and 10 (zero at f = 0).
double envelope_shape(double f);

// Eq. 9: R_sb = 0.34 (B/D) R_cb f [1 + 2 ln(1/f)].
double bond_shear_strength(double width, double diameter, double r_cb, double f);

// Eq. 10: R_rb = 0.1 B R_cb f [1 + 2 ln(1/f)].
double bond_rolling_strength(double width, double r_cb, double f);

// Everything a bond needs at run time, fixed when it forms.
struct BondConstants {
  double width = 0.0;          // B (weathered, Eq. 1)
  double diameter = 0.0;       // D
  double thickness = 0.0;      // H
  double kn = 0.0, ks = 0.0, km = 0.0;  // Eq. 5 and after Eq. 4: K_s = K_n/c, K_m = 0.2 B^2 K_n
  double r_cb = 0.0, r_tb = 0.0;        // Eqs. 6, 7
  double shear_scale = 0.0;    // 0.34 (B/D) R_cb: R_sb = shear_scale * shape(f)
  double rolling_scale = 0.0;  // 0.1 B R_cb:      R_rb = rolling_scale * shape(f)
};

// Builds the constants of a bond between disks of radii r1, r2 with centre gap g0 >= 0 at
// bonding, out-of-plane length L. Throws InputError if alpha >= alpha_cri.
BondConstants make_bond_constants(double r1, double r2, double centre_gap, double length_l,
                                  const BondParams& p);

// Eq. 8 with the compressive and tensile cut-offs: the failure type of an intact bond
// carrying (F_n^b, F_s^b, M^b), or none if it holds.
BondFailureType classify_failure(double fn, double fs, double m, const BondConstants& c);

// Eqs. 11 to 13: limits that a broken bond in compression keeps. F_n^b = lambda R_cb,
// |F_s^b| <= 0.34 (B/D) R_cb f, |M^b| <= 0.1 B R_cb f with f at F_n^b = lambda R_cb.
// Reads only r_cb, r_tb, shear_scale and rolling_scale of `c` (what a pair keeps at run time).
struct PostFailureLimits {
  double normal_force;
  double shear_cap;
  double moment_cap;
};
PostFailureLimits post_failure_limits(const BondConstants& c, double lambda);

}  // namespace dem
