#pragma once
// The virtual lab's tests, by name: what each is (its spec schema, its outcomes, the length
// that turns a strain rate into a loading speed) and how it runs, returning one LabResult.
// calibrate, converge, study and `dem lab` find tests here, so a new test is one file that
// registers itself in lab_registry.cpp, and every tool can run it.
//
// Specs travel as JSON objects of the test's schema fields (SI units, alpha in percent, choices
// by name): complete_spec fills the defaults and checks every field as the user wrote it.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/schema_json.hpp"
#include "engine/lab/lab_result.hpp"
#include "engine/lab/lab_test.hpp"
#include "engine/lab/micro_params.hpp"

namespace dem::lab {

// The lengths the converged settings are transferred by (lab/converged_settings.hpp).
struct SpecimenScale {
  double gauge = 0;         // loading speed = strain rate x gauge (m)
  double smaller_side = 0;  // resolution = particles across this (m)
};

// What a test's curves run against, as written in files: its name (a VTK field, a .pvd time)
// and unit ("" for a strain); column() is the CSV column name, unit attached.
struct Abscissa {
  std::string name;  // "strain" or "shear_displacement"
  std::string unit;  // "" or "m"
  std::string column() const { return unit.empty() ? name : name + "_" + unit; }
  bool is_length() const { return unit == "m"; }
};

struct LabTestType {
  std::string name;         // "ucs", "brazilian", "direct_shear": the command-line, file and database scene name
  std::string description;  // one line
  Abscissa abscissa;        // the series' x
  std::vector<std::string> outcomes;  // the outcome names it reports
  // The outcomes it exists for, shown first wherever runs are listed (ucs: E, nu, ucs;
  // brazilian: tensile; direct_shear: peak_stress).
  std::vector<std::string> key_outcomes;
  // What convergence studies measure the error of (docs/speed-accuracy.md): the key outcomes
  // and the landmarks a loading control could move, where the seeds resolve them.
  std::vector<std::string> convergence_outcomes;
  // A small, cheap specimen of the test (fields given over the spec's defaults): what the
  // convergence studies run (docs/speed-accuracy.md), some 500-2000 particles at d_mean = 1 mm.
  nlohmann::json small_spec = nlohmann::json::object();

  // The complete spec: defaults, overridden by `given` (strict: unknown fields, wrong types,
  // out-of-range values and impossible geometry refused with InputError naming `where`).
  std::function<nlohmann::json(const nlohmann::json& given, const std::string& where)> complete_spec;
  std::function<std::vector<std::string>()> spec_fields;
  std::function<std::vector<schema::FieldInfo>()> spec_info;
  std::function<std::string()> spec_reference;  // a Markdown table of the spec fields
  std::function<nlohmann::json()> spec_json_schema;  // the spec's JSON Schema properties (editors)
  std::function<SpecimenScale(const nlohmann::json& spec)> scale;
  // Runs one specimen of the (complete) spec with these micro-parameters, lab settings and seed.
  std::function<LabResult(const MicroParams&, const nlohmann::json& spec, const LabSettings&, std::uint64_t seed,
                          const RunContext&)>
      run;
  // Everything a run would refuse, checked before anything is written: the spec, the lab
  // settings, the micro-parameters and their relations (alpha < alpha_critical).
  std::function<void(const MicroParams&, const nlohmann::json& spec, const LabSettings&, const std::string& where)>
      check;
};

const std::vector<LabTestType>& lab_tests();
std::vector<std::string> lab_test_names();
// The test, or InputError "<where>: unknown lab test '<name>' (allowed: ucs, brazilian, ...)".
const LabTestType& lab_test(std::string_view name, std::string_view where);
// The test of this name (a run's scene in the database), or nullptr for none.
const LabTestType* find_lab_test(std::string_view name);

// Builds a registry entry from a typed spec with its schema:
//   relations(spec, where): the checks across fields (geometry that must fit);
//   scale(spec), alpha(spec): the specimen lengths and the weathering condition (fraction);
//   run(micro, spec, lab, seed, context).
template <class Spec>
LabTestType make_lab_test(std::string name, std::string description, Abscissa abscissa,
                          std::vector<std::string> outcomes, const schema::Schema<Spec>& spec_schema,
                          std::function<void(const Spec&, const std::string&)> relations,
                          std::function<SpecimenScale(const Spec&)> scale, std::function<double(const Spec&)> alpha,
                          std::function<LabResult(const MicroParams&, const Spec&, const LabSettings&, std::uint64_t,
                                                  const RunContext&)>
                              run) {
  LabTestType t;
  t.name = std::move(name);
  t.description = std::move(description);
  t.abscissa = std::move(abscissa);
  t.outcomes = std::move(outcomes);
  const auto parse = [&spec_schema, relations](const nlohmann::json& given, const std::string& where) {
    Spec s;
    schema::read_json(spec_schema, s, given.is_null() ? nlohmann::json::object() : given, where);
    if (relations) relations(s, where);
    return s;
  };
  t.complete_spec = [parse, &spec_schema](const nlohmann::json& given, const std::string& where) {
    return schema::to_json(spec_schema, parse(given, where));
  };
  t.spec_fields = [&spec_schema] { return spec_schema.names(); };
  t.spec_info = [&spec_schema] { return schema::describe(spec_schema); };
  t.spec_reference = [&spec_schema] { return schema::markdown_table(spec_schema, Spec{}); };
  t.spec_json_schema = [&spec_schema] { return schema::json_schema_properties(spec_schema, Spec{}); };
  t.scale = [parse, scale](const nlohmann::json& spec) { return scale(parse(spec, "spec")); };
  t.run = [parse, run](const MicroParams& p, const nlohmann::json& spec, const LabSettings& lab, std::uint64_t seed,
                       const RunContext& context) { return run(p, parse(spec, "spec"), lab, seed, context); };
  t.check = [parse, alpha](const MicroParams& p, const nlohmann::json& spec, const LabSettings& lab,
                           const std::string& where) {
    const Spec s = parse(spec, where);
    validate(p, where);
    validate(lab, where);
    check_alpha(alpha(s), p.contact.bond.alpha_critical, where);
  };
  return t;
}

// The schema field for alpha, given in percent and held as a fraction: [](Spec& s) -> double& {...}.
template <class Spec, class Ref>
schema::Field<Spec> alpha_field(Ref ref) {
  schema::Field<Spec> f = schema::number<Spec>(
      "alpha", "%", schema::Range::closed_open(0, 100),
      "dissolved bond mass, percent of the initial (Eq. 1; paper: 0, 5, 10, 20); below alpha_critical", ref);
  f.get = [ref](const Spec& s) { return 100.0 * ref(const_cast<Spec&>(s)); };
  f.set = [ref](Spec& s, double percent) { ref(s) = percent / 100.0; };
  f.group = "test";
  return f;
}

}  // namespace dem::lab
