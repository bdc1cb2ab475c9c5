#include "lab/micro_params.hpp"

#include <cmath>
#include <functional>
#include <utility>

#include "core/errors.hpp"

namespace dem::lab {
namespace {

struct Field {
  std::string name;
  std::function<double&(MicroParams&)> ref;
};

const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      {"kn", [](MicroParams& p) -> double& { return p.contact.particle.kn; }},
      {"ks", [](MicroParams& p) -> double& { return p.contact.particle.ks; }},
      {"friction", [](MicroParams& p) -> double& { return p.contact.particle.mu; }},
      {"rolling_coefficient", [](MicroParams& p) -> double& { return p.contact.particle.beta; }},
      {"density", [](MicroParams& p) -> double& { return p.density; }},
      {"bond_modulus", [](MicroParams& p) -> double& { return p.contact.bond.modulus; }},
      {"bond_compressive_strength", [](MicroParams& p) -> double& { return p.contact.bond.compressive_strength; }},
      {"bond_tensile_strength", [](MicroParams& p) -> double& { return p.contact.bond.tensile_strength; }},
      {"spreading_ratio", [](MicroParams& p) -> double& { return p.contact.bond.spreading_ratio; }},
      {"shear_stiffness_ratio", [](MicroParams& p) -> double& { return p.contact.bond.shear_stiffness_ratio; }},
      {"residual_ratio", [](MicroParams& p) -> double& { return p.contact.bond.residual_ratio; }},
      {"alpha_critical", [](MicroParams& p) -> double& { return p.contact.bond.alpha_critical; }},
      {"alpha", [](MicroParams& p) -> double& { return p.contact.bond.alpha; }},
      {"thickness", [](MicroParams& p) -> double& { return p.thickness; }},
  };
  return f;
}

const Field& field(const std::string& name) {
  for (const auto& f : fields())
    if (f.name == name) return f;
  std::string known;
  for (const auto& f : fields()) known += (known.empty() ? "" : ", ") + f.name;
  throw InputError("unknown micro-parameter '" + name + "' (known: " + known + ")");
}

}  // namespace

const std::vector<std::string>& micro_param_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& f : fields()) n.push_back(f.name);
    return n;
  }();
  return names;
}

double get_param(const MicroParams& p, const std::string& name) {
  MicroParams copy = p;
  return field(name).ref(copy);
}

void set_param(MicroParams& p, const std::string& name, double value) { field(name).ref(p) = value; }

nlohmann::json to_json(const MicroParams& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& name : micro_param_names()) j[name] = get_param(p, name);
  return j;
}

MicroParams micro_params_from_json(const nlohmann::json& j, const std::string& context) {
  if (!j.is_object()) throw InputError(context + ": expected a JSON object of micro-parameters");
  MicroParams p;
  for (const auto& [key, value] : j.items()) {
    if (!value.is_number())
      throw InputError(context + "." + key + ": expected a number");
    try {
      set_param(p, key, value.get<double>());
    } catch (const InputError& e) {
      throw InputError(context + ": " + e.what());
    }
  }
  validate(p);
  return p;
}

void validate(const MicroParams& p) {
  validate(p.contact.particle, "particle contact");
  validate(p.contact.bond);
  if (!(std::isfinite(p.density) && p.density > 0))
    throw InputError("density must be a positive number of kg/m^3 (got " + std::to_string(p.density) + ")");
  if (!(std::isfinite(p.thickness) && p.thickness > 0))
    throw InputError("thickness must be a positive length in m (got " + std::to_string(p.thickness) + ")");
}

std::pair<std::string, double> parse_assignment(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--set '" + text + "': expected name=value");
  const std::string name = text.substr(0, eq), value = text.substr(eq + 1);
  try {
    std::size_t used = 0;
    const double v = std::stod(value, &used);
    if (used != value.size()) throw std::invalid_argument(value);
    return {name, v};
  } catch (const std::exception&) {
    throw InputError("--set " + name + ": '" + value + "' is not a number");
  }
}

}  // namespace dem::lab
