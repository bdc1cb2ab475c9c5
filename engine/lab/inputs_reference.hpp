#pragma once
// One reference page for the fields of the input files, made from the schemas themselves
// (docs/inputs.md is this text; a test fails when the two differ, so the page cannot drift):
// the micro-parameters and model options, the lab settings, and the spec of every registered
// lab test, each field with its unit, allowed range, default and meaning.
#include <string>

namespace dem::lab {

std::string inputs_reference();

}  // namespace dem::lab
