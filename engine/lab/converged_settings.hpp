#pragma once
// The converged settings of a lab test: the cheapest loading rate, time-step factor, damping
// and resolution that the convergence studies (docs/speed-accuracy.md, `dem converge choose`)
// found within a tolerance of the highest-fidelity ones. calibrate and study start from them
// unless the input file or the command line says otherwise.
//
// They come from chosen-<test>.json as written by `dem converge choose`; the project ships the
// measured ones in campaigns/converged/. Only the knobs the file has data for are applied
// (its "knobs" object); the others keep the lab defaults.
//
// A loading rate is transferred between specimens as a strain rate (speed = strain_rate x
// gauge: UCS height, disk diameter, shear-box height), a resolution as particles across the
// smaller side (d_mean = side / particles_across): the inertial number and the discretisation
// error are the same then.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/lab/lab_test.hpp"

namespace dem::lab {

struct ConvergedKnob {
  double value = 0;       // the chosen value (loading_speed: m/s at the file's specimen)
  double reference = 0;   // the highest-fidelity value it was compared with
  double error = 0;       // relative error of the outcome against the reference
  double cost_ratio = 1;  // particle-steps of the reference / of the chosen value
  // Whether the data show the value inside the tolerance (error + 2 standard errors); files
  // written before this field existed say nothing.
  std::optional<bool> resolved;
  double error_se = 0;
  // What the error was held to: the tolerance, or the outcome's seed standard error where larger
  // (0 in files written before this field: the tolerance).
  double allowance = 0;
};

struct ConvergedSettings {
  std::string test;    // "ucs", "brazilian", "direct_shear"
  std::string source;  // the file read
  double tolerance = 0.02;
  std::optional<double> strain_rate;       // 1/s, with its knob "loading_speed"
  // The loading control chosen with that rate ("loading"; files written before the field
  // existed chose among fixed rates only, and say nothing).
  std::optional<Loading> loading;
  std::optional<double> dt_factor;         // knob "dt_factor"
  std::optional<double> local_damping;     // knob "local_damping"
  std::optional<double> particles_across;  // knob "resolution"
  std::vector<std::pair<std::string, ConvergedKnob>> knobs;  // as in the file, for reports
};

// The file's contents; InputError naming `source` and the field for a malformed file.
ConvergedSettings converged_settings_from_json(const nlohmann::json& j, const std::string& source);

// <dir>/chosen-<test>.json (test as in the lab registry), or nothing if the file does not exist (InputError if it is unreadable
// or malformed).
std::optional<ConvergedSettings> read_converged_settings(const std::filesystem::path& dir, const std::string& test);

// The lab fields an input file set itself: those are kept. The converged loading control comes
// with its rate: it is applied only where neither loading nor loading_speed is given.
struct GivenLabFields {
  bool loading_speed = false, loading = false, dt_factor = false, local_damping = false, d_mean = false;
};

// Applies the converged knobs to `lab` (and `d_mean`, the mean particle diameter) for a specimen
// with this gauge and smaller side, except the given fields. Returns one line per knob saying what
// was set and why, or why not.
std::vector<std::string> apply_converged_settings(const ConvergedSettings& c, double gauge, double smaller_side,
                                                  const GivenLabFields& given, LabSettings& lab, double& d_mean);

// The same for a registry test: its scale from the spec, d_mean in the spec (which is completed
// again afterwards).
struct LabTestType;
std::vector<std::string> apply_converged_settings(const ConvergedSettings& c, const LabTestType& test,
                                                  const GivenLabFields& given, LabSettings& lab, nlohmann::json& spec);

// The file name of a test's chosen settings: chosen-<test>.json.
std::string converged_file_name(const std::string& test);

}  // namespace dem::lab
