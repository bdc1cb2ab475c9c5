#pragma once
// The micro-parameters of the cemented-rock model (paper Table 1) as one value: what
// `calibrate` fits and writes to results/calibrated.json, and what lab tests and the study read.
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/laws/rock_contact.hpp"

namespace dem::lab {

struct MicroParams {
  RockContactParams contact;  // particle contact (k_n, k_s, mu_p, beta_p) and bond (E_b, sigma_c, ...)
  double density = 2700.0;    // rho (kg/m^3), Table 1
  double thickness = 1.0;     // out-of-plane length L (m), MODEL-NOTES
};

// The JSON field names, in the order they are written. Each maps to one double of MicroParams.
// kn, ks (N/m), friction, rolling_coefficient, density (kg/m^3), bond_modulus (Pa),
// bond_compressive_strength (Pa), bond_tensile_strength (Pa), spreading_ratio,
// shear_stiffness_ratio, residual_ratio (lambda), alpha_critical, alpha (fraction), thickness (m).
const std::vector<std::string>& micro_param_names();

// Reads / writes a named field; throws InputError for an unknown name.
double get_param(const MicroParams& p, const std::string& name);
void set_param(MicroParams& p, const std::string& name, double value);

// JSON object with every field. from_json starts from Table 1 defaults, overrides the fields
// given, rejects unknown fields and validates ranges (InputError naming the field).
nlohmann::json to_json(const MicroParams& p);
MicroParams micro_params_from_json(const nlohmann::json& j, const std::string& context = "parameters");

// Checks every range (InputError naming the field and the allowed range).
void validate(const MicroParams& p);

// A command-line assignment `name=value` (e.g. --set kn=2e8); InputError if malformed.
std::pair<std::string, double> parse_assignment(const std::string& text);

}  // namespace dem::lab
