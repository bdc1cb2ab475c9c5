#include "engine/lab/micro_params.hpp"

#include "common/errors.hpp"

#include "common/schema_json.hpp"

namespace dem::lab {

const schema::Schema<MicroParams>& micro_schema() {
  using P = MicroParams;
  using schema::Range;
  static const schema::Schema<P> s = [] {
    std::vector<schema::Field<P>> f =
        schema::Schema<P>::lift(particle_contact_schema(), [](P& p) -> ParticleContactParams& { return p.contact.particle; }, "");
    f.insert(f.begin() + 4, schema::number<P>("density", "kg/m^3", Range::positive(), "particle density rho (Table 1: 2700)",
                                              [](P& p) -> double& { return p.density; }, schema::Scale::log));
    f[4].group = "particle";
    for (auto& g : schema::Schema<P>::lift(bond_schema(), [](P& p) -> BondParams& { return p.contact.bond; }, ""))
      f.push_back(std::move(g));
    f.push_back(schema::choice<P, BondContacts>(
        "bond_contacts", "which pairs of rock particles get a bond at installation",
        [](P& p) -> BondContacts& { return p.bonding.contacts; },
        {{BondContacts::gap, {"gap", "every pair closer than bond_gap * d_mean"}},
         {BondContacts::touching, {"touching", "pairs in contact only"}},
         {BondContacts::coordination, {"coordination", "the closest pairs until the mean bonds per particle reach bond_coordination"}}}));
    f.push_back(schema::number<P>("bond_gap", "-", Range::closed_open(0, 0.5),
                                  "largest gap a bond bridges, as a share of the mean diameter (bond_contacts gap)",
                                  [](P& p) -> double& { return p.bonding.gap; }));
    f.push_back(schema::number<P>("bond_coordination", "-", Range::open_closed(0, 6),
                                  "mean number of bonds per rock particle (bond_contacts coordination)",
                                  [](P& p) -> double& { return p.bonding.coordination; }));
    for (std::size_t k = f.size() - 3; k < f.size(); ++k) f[k].group = "model";
    return schema::Schema<P>("micro-parameter", std::move(f));
  }();
  return s;
}

std::vector<std::string> micro_param_names() { return micro_schema().names(); }

double get_param(const MicroParams& p, const std::string& name) {
  const auto& f = micro_schema().field(name, "parameters");
  if (f.kind == schema::Kind::choice) throw InputError("parameters: " + name + " is a model option, not a number");
  return f.get(p);
}

void set_param(MicroParams& p, const std::string& name, double value) {
  micro_schema().set_number(p, name, value, "parameters");
}

nlohmann::json to_json(const MicroParams& p) { return schema::to_json(micro_schema(), p); }

ParametersFile parameters_file_from_json(const nlohmann::json& j, const std::string& where) {
  ParametersFile f;
  if (j.is_object() && j.contains("parameters")) {
    for (const auto& [key, value] : j.items())
      if (key != "parameters" && key != "calibration")
        throw InputError(where + ": next to \"parameters\" only \"calibration\" is allowed, not \"" + key + "\"");
    if (j.contains("calibration") && !j.at("calibration").is_object())
      throw InputError(where + ": \"calibration\" must be an object");
    f.calibration = j.value("calibration", nlohmann::json());
    f.micro = micro_params_from_json(j.at("parameters"), where + ": parameters");
    return f;
  }
  nlohmann::json plain = j;
  // A file that carries only its calibration beside the fields (an older calibrated.json).
  if (plain.is_object() && plain.contains("calibration")) {
    f.calibration = plain.at("calibration");
    plain.erase("calibration");
  }
  f.micro = micro_params_from_json(plain, where);
  return f;
}

std::string ParametersFile::unmet() const {
  if (!calibration.is_object() || !calibration.contains("targets_met") || calibration.at("targets_met") != false) return "";
  return calibration.value("result", std::string("targets not met"));
}

MicroParams micro_params_from_json(const nlohmann::json& j, const std::string& where) {
  MicroParams p;
  schema::read_json(micro_schema(), p, j, where);
  validate(p, where);
  return p;
}

void validate(const MicroParams& p, std::string_view where) {
  micro_schema().validate(p, where);
}

std::pair<std::string, std::string> split_assignment(const std::string& text, std::string_view option) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(std::string(option) + " '" + text + "': expected name=value");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

RockContactParams contact_params(const MicroParams& p, double alpha) {
  RockContactParams c = p.contact;
  c.bond.alpha = alpha;  // Eq. 1: the weathering of this test
  return c;
}

}  // namespace dem::lab
