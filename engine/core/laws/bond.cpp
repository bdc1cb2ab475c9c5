#include "bond.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "../errors.hpp"

namespace dem {

namespace {
void require(bool ok, const std::string& field, const std::string& range, double value) {
  if (!ok)
    throw InputError("bond parameter '" + field + "' = " + std::to_string(value) + " is out of range: allowed " + range);
}
}  // namespace

void validate(const BondParams& p) {
  require(p.modulus > 0, "E_b", "> 0 Pa", p.modulus);
  require(p.compressive_strength > 0, "sigma_c", "> 0 Pa", p.compressive_strength);
  require(p.tensile_strength > 0, "sigma_t", "> 0 Pa", p.tensile_strength);
  require(p.spreading_ratio > 0 && p.spreading_ratio < 1, "sp_b", "0 < sp_b < 1", p.spreading_ratio);
  require(p.alpha_critical > 0 && p.alpha_critical <= 1, "alpha_cri", "0 < alpha_cri <= 1", p.alpha_critical);
  require(p.alpha >= 0 && p.alpha < p.alpha_critical, "alpha",
          "0 <= alpha < alpha_cri = " + std::to_string(p.alpha_critical) + " (fraction, Eq. 1)", p.alpha);
  require(p.shear_stiffness_ratio > 0, "bond_shear_stiffness_ratio", "> 0", p.shear_stiffness_ratio);
  require(p.residual_ratio >= 0 && p.residual_ratio <= 1, "lambda", "0 <= lambda <= 1", p.residual_ratio);
}

const char* to_string(BondFailureType t) {
  switch (t) {
    case BondFailureType::none: return "none";
    case BondFailureType::tensile: return "tensile";
    case BondFailureType::compressive: return "compressive";
    case BondFailureType::tst: return "TST";
    case BondFailureType::cst: return "CST";
  }
  return "unknown";
}

double common_diameter(double d1, double d2) { return 2.0 * d1 * d2 / (d1 + d2); }

double weathered_width(double initial_width, double alpha, double alpha_critical) {
  if (!(alpha >= 0.0 && alpha < alpha_critical))
    throw InputError("alpha = " + std::to_string(alpha) + " is out of range: allowed 0 <= alpha < alpha_cri = " +
                     std::to_string(alpha_critical));
  const double remaining = 1.0 - alpha / alpha_critical;
  return initial_width * remaining * remaining;  // Eq. 1
}

double average_thickness(double r1, double r2, double initial_width, double centre_gap) {
  // Mean depth of a circular arc of radius R below its chord over |s| <= B/2:
  // R - sqrt(R^2 - B^2/4)/2 - (R^2/B) asin(B/(2R)).
  auto arc_depth = [initial_width](double r) {
    const double half = 0.5 * initial_width;
    return r - 0.5 * std::sqrt(r * r - half * half) - (r * r / initial_width) * std::asin(half / r);
  };
  return centre_gap + arc_depth(r1) + arc_depth(r2);
}

double bond_normal_stiffness(double modulus, double width, double thickness_h, double length_l) {
  return modulus * width * length_l / thickness_h;  // Eq. 5 (with the out-of-plane length L)
}

double bond_compressive_strength(double sigma_c, double width, double length_l, double diameter,
                                 double thickness_h) {
  return sigma_c * width * length_l * std::pow(width / diameter, 0.52) *
         std::exp(-0.65 * thickness_h / width);  // Eq. 6
}

double bond_tensile_strength(double sigma_t, double width, double length_l, double diameter,
                             double thickness_h) {
  return sigma_t * width * length_l * std::pow(width / diameter, 0.40) *
         std::exp(0.84 * thickness_h / width);  // Eq. 7
}

double stress_ratio(double normal_force, double r_cb, double r_tb) {
  return std::clamp((r_cb - normal_force) / (r_cb + r_tb), 0.0, 1.0);  // f, after Eq. 10
}

double envelope_shape(double f) { return f > 0.0 ? f * (1.0 + 2.0 * std::log(1.0 / f)) : 0.0; }

double bond_shear_strength(double width, double diameter, double r_cb, double f) {
  return 0.34 * (width / diameter) * r_cb * envelope_shape(f);  // Eq. 9
}

double bond_rolling_strength(double width, double r_cb, double f) {
  return 0.1 * width * r_cb * envelope_shape(f);  // Eq. 10
}

BondConstants make_bond_constants(double r1, double r2, double centre_gap, double length_l,
                                  const BondParams& p) {
  BondConstants c;
  c.diameter = common_diameter(2.0 * r1, 2.0 * r2);
  const double initial_width = p.spreading_ratio * c.diameter;  // B_i = sp_b D
  c.width = weathered_width(initial_width, p.alpha, p.alpha_critical);
  // H is fixed by the geometry at bonding; weathering changes only B (docs/model.md).
  c.thickness = average_thickness(r1, r2, initial_width, std::max(centre_gap, 0.0));
  c.kn = bond_normal_stiffness(p.modulus, c.width, c.thickness, length_l);
  c.ks = c.kn / p.shear_stiffness_ratio;      // K_s^b = K_n^b / constant
  c.km = 0.2 * c.width * c.width * c.kn;      // K_m^b = 0.2 B^2 K_n^b (after Eq. 4)
  c.r_cb = bond_compressive_strength(p.compressive_strength, c.width, length_l, c.diameter, c.thickness);
  c.r_tb = bond_tensile_strength(p.tensile_strength, c.width, length_l, c.diameter, c.thickness);
  c.shear_scale = 0.34 * (c.width / c.diameter) * c.r_cb;  // Eq. 9 without the f-shape
  c.rolling_scale = 0.1 * c.width * c.r_cb;                // Eq. 10 without the f-shape
  return c;
}

BondFailureType classify_failure(double fn, double fs, double m, const BondConstants& c) {
  if (fn >= c.r_cb) return BondFailureType::compressive;  // Eq. 2, compressive limit (f = 0)
  if (-fn >= c.r_tb) return BondFailureType::tensile;     // Eq. 2, tensile limit (f = 1)
  const double shape = envelope_shape(stress_ratio(fn, c.r_cb, c.r_tb));
  const double r_sb = c.shear_scale * shape;    // Eq. 9
  const double r_rb = c.rolling_scale * shape;  // Eq. 10
  // Eq. 8 as an inequality: the bond fails on or outside the ellipse.
  if (fs * fs * (r_rb * r_rb) + m * m * (r_sb * r_sb) >= (r_sb * r_sb) * (r_rb * r_rb))
    return fn < 0.0 ? BondFailureType::tst : BondFailureType::cst;
  return BondFailureType::none;
}

PostFailureLimits post_failure_limits(const BondConstants& c, double lambda) {
  const double fn = lambda * c.r_cb;                    // Eq. 11
  const double f = stress_ratio(fn, c.r_cb, c.r_tb);
  // Eqs. 12 and 13, with R_c read as R_cb: 0.34 (B/D) R_cb f and 0.1 B R_cb f. Written with
  // the stored scales (shear_scale = 0.34 (B/D) R_cb, rolling_scale = 0.1 B R_cb), since the
  // pair loop rebuilds a bond's constants from what it keeps per pair, without B and D.
  return {fn, c.shear_scale * f, c.rolling_scale * f};
}

}  // namespace dem
