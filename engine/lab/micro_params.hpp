#pragma once
// The micro-parameters of the cemented-rock model (paper Table 1) and the readings of the
// paper the model leaves open (docs/model.md), as one value: what `calibrate` fits and writes
// to results/calibrated.json, and what every lab test and the study read. One schema
// (micro_schema) names each field as it is written in files and on the command line.
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/schema.hpp"
#include "engine/core/laws/rock_contact.hpp"

namespace dem::lab {

// Which pairs of rock particles get a bond at installation (docs/model.md, reading 2). The
// frictionless packing at e = 0.20 leaves many pairs at tiny gaps: at gap 0 a particle has about
// 2.5 bonded neighbours, within 2 % of d_mean about 4.
enum class BondContacts : std::int64_t {
  gap = 0,           // every pair closer than bond_gap * d_mean
  touching = 1,      // pairs in contact only (overlap >= 0)
  coordination = 2,  // the closest pairs until the mean bond count per particle is bond_coordination
};

struct BondingRule {
  BondContacts contacts = BondContacts::gap;
  double gap = 0.05;          // share of the mean particle diameter (rule gap; docs/model.md, reading 2)
  double coordination = 4.0;  // mean bonds per rock particle (rule coordination)
};

struct MicroParams {
  RockContactParams contact;  // particle contact (k_n, k_s, mu_p, beta_p) and bond (E_b, sigma_c, ...)
  double density = 2700.0;    // rho (kg/m^3), Table 1
  BondingRule bonding;
};

const schema::Schema<MicroParams>& micro_schema();

// The JSON field names in schema order (kn, ks, friction, ..., bond_coordination).
std::vector<std::string> micro_param_names();

// A number field by name (InputError for an unknown or non-number field).
double get_param(const MicroParams& p, const std::string& name);
// Range-checked (InputError naming the field as written and the allowed range).
void set_param(MicroParams& p, const std::string& name, double value);

// JSON object with every field. from_json starts from Table 1 defaults, overrides the fields
// given, rejects unknown fields, wrong types and out-of-range values (InputError naming the field).
nlohmann::json to_json(const MicroParams& p);
MicroParams micro_params_from_json(const nlohmann::json& j, const std::string& where = "parameters");

// A parameters file as every command reads it: the micro-parameters as one object, or a
// calibrated.json, {"parameters": {...}, "calibration": {...}} with nothing else beside them.
struct ParametersFile {
  MicroParams micro;
  nlohmann::json calibration;  // the calibration's metadata (null for plain parameters)
  // A calibration that says it did not meet its targets: its result word; "" otherwise.
  std::string unmet() const;
};
ParametersFile parameters_file_from_json(const nlohmann::json& j, const std::string& where);

// Checks every range (InputError naming the field and the allowed range).
void validate(const MicroParams& p, std::string_view where = "parameters");

// A command-line assignment `name=value`, split (InputError if there is no name or no '=').
std::pair<std::string, std::string> split_assignment(const std::string& text, std::string_view option = "--set");

// The parameters with the test condition alpha (fraction) applied to the bond law.
RockContactParams contact_params(const MicroParams& p, double alpha);

}  // namespace dem::lab
