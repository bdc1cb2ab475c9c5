#include "engine/lab/inputs_reference.hpp"

#include "common/schema_json.hpp"
#include "engine/lab/lab_registry.hpp"
#include "engine/lab/lab_test.hpp"
#include "engine/lab/micro_params.hpp"

namespace dem::lab {

std::string inputs_reference() {
  std::string out =
      "# Input fields\n\n"
      "Generated from the schemas by `dem inputs > docs/inputs.md` (a test fails when this page and the\n"
      "schemas disagree). Every field below is written with this name in parameter files, campaign\n"
      "files, `--set NAME=VALUE` of `dem lab` and `study sweep NAME=v1,v2`; error messages use the\n"
      "same name. SI units.\n\n"
      "## Micro-parameters and model options\n\n"
      "A parameters file (`results/calibrated.json`, a campaign's `parameters`, `calibrate`'s\n"
      "`fixed` and `free`), or `--set NAME=VALUE` of `dem lab`. Defaults: the paper's Table 1 and\n"
      "the readings of docs/model.md.\n\n" +
      schema::markdown_table(micro_schema(), MicroParams{}) +
      "\n## Lab settings\n\n"
      "The `lab` section of a campaign or calibration spec, `--set lab.NAME=VALUE` of `dem lab`, a\n"
      "sweep dimension. Left open, the loading speed, time-step factor and damping come from the\n"
      "converged settings (docs/speed-accuracy.md).\n\n" +
      schema::markdown_table(lab_settings_schema(), LabSettings{});
  for (const LabTestType& t : lab_tests()) {
    out += "\n## Test `" + t.name + "`\n\n" + t.description +
           ". The `spec` section of a campaign with `\"test\": \"" + t.name + "\"`, `--set " + t.name +
           ".NAME=VALUE` or `--set spec.NAME=VALUE` of `dem lab`, a sweep dimension.\n\n" + t.spec_reference();
  }
  return out;
}

namespace {

nlohmann::json schema_document(const std::string& title, nlohmann::json properties) {
  return {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
          {"title", title},
          {"type", "object"},
          {"additionalProperties", false},
          {"properties", std::move(properties)}};
}

}  // namespace

std::map<std::string, nlohmann::json> input_json_schemas() {
  std::map<std::string, nlohmann::json> out;
  out["micro-parameters.schema.json"] = schema_document(
      "micro-parameters and model options (docs/inputs.md)", schema::json_schema_properties(micro_schema(), MicroParams{}));
  out["lab-settings.schema.json"] = schema_document(
      "lab settings (docs/inputs.md)", schema::json_schema_properties(lab_settings_schema(), LabSettings{}));
  for (const LabTestType& t : lab_tests())
    out[t.name + "-spec.schema.json"] = schema_document("spec of the lab test " + t.name + " (docs/inputs.md)",
                                                        t.spec_json_schema());
  return out;
}

}  // namespace dem::lab
