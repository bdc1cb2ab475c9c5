#pragma once
// The sensitivity stage in the calibration's report: a table of elasticities, the directions
// that change no property, the reach of the free parameters and what freeing one more would do
// (text for the terminal, and the "sensitivity" object of --json and calibrated.json).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibrate/sensitivity.hpp"
#include "calibrate/spec.hpp"

namespace dem::calibrate {

// {"evaluation" (1-based), "step", "trust_steps", "seeds", "parameters": [{"name", "free", "value", "elasticity": {"E", "nu", "ucs",
//  "tensile"}}], "null_directions": [{parameter: component}], "reach": reach_json (free
//  parameters, with "measured": {"evaluation", "rel_error": {property: e}} or null), "freeing":
//  [reach_json + {"parameter"}] (best first), "failed": [names]}.
// A reach: {"reachable", "worst" (max |error| / tolerance), "limiting", "predicted": {property:
// relative error}, "factors": {parameter: value factor}, "at_bound": [names at their bound or
// range], "at_trust": [names at the edge of the trusted region]}.
nlohmann::json sensitivity_json(const CalibrationSpec& spec, const Sensitivity& s);

// The report's section, from "Sensitivity at ..." to the freeing lines.
std::string sensitivity_text(const CalibrationSpec& spec, const Sensitivity& s);

}  // namespace dem::calibrate
