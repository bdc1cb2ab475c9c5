#pragma once
// One reference page for the fields of the input files, made from the schemas themselves
// (docs/inputs.md is this text; a test fails when the two differ, so the page cannot drift):
// the micro-parameters and model options, the lab settings, and the spec of every registered
// lab test, each field with its unit, allowed range, default and meaning.
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace dem::lab {

std::string inputs_reference();

// The same fields as JSON Schema (draft 2020-12) documents for editors, by file name:
// micro-parameters.schema.json (a parameters file), lab-settings.schema.json (a `lab`
// section) and <test>-spec.schema.json (a campaign's `spec` section). Unknown fields are
// refused, as the tools refuse them.
std::map<std::string, nlohmann::json> input_json_schemas();

}  // namespace dem::lab
