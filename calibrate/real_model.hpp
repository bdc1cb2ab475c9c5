#pragma once
// The real macro model: the DEM virtual lab's uniaxial compression (E, nu, UCS) and Brazilian
// (tensile strength) tests, lab::run_ucs and lab::run_brazilian. Only the `calibrate`
// executable links this; the library and its tests use injected models.
#include "calibrate/macro_model.hpp"
#include "lab/lab_test.hpp"
#include "lab/macro_tests.hpp"

namespace dem::calibrate {

// Model id "dem". lab.threads is the OpenMP thread count inside each run (the calibration runs
// several tests at once; see --threads).
MacroModel real_macro_model(const lab::UcsSpec& ucs, const lab::LabSettings& lab_ucs,
                            const lab::BrazilianSpec& brazilian, const lab::LabSettings& lab_brazilian);

}  // namespace dem::calibrate
