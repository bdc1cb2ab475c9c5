// The calibration targets parser (calibrate/spec.cpp) on arbitrary bytes.
#include "calibrate/spec.hpp"
#include "common/errors.hpp"
#include "common/json_file.hpp"
#include "fuzz/fuzz_target.hpp"

DEM_FUZZ_TARGET(targets) {
  try {
    (void)dem::calibrate::parse_spec(dem::parse_json_strict(dem::fuzz::text(data, size), "targets"));
  } catch (const dem::InputError&) {
  }
  return 0;
}
