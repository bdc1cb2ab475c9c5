#pragma once
// One convergence run: a lab test of the registry at its small default specimen, with one knob
// changed. The runner is a function, so that tests inject a fake one.
#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "converge/convergence.hpp"
#include "engine/lab/lab_registry.hpp"

namespace dem::converge {

// The test at its default fidelity (docs/speed-accuracy.md): small specimens so that a study
// is cheap: UCS 2.5 x 5 cm (~1270 particles), Brazilian disk 2.5 cm (~470), direct shear
// 6 x 3.6 cm (~2000) with the paper's joint geometry scaled down.
struct BaseSpec {
  std::string test = "ucs";      // a lab_tests() name
  lab::MicroParams params;       // Table 1
  lab::LabSettings settings;     // lab defaults
  nlohmann::json spec;           // the complete test spec (registry schema)
  std::string cache_dir;         // sample cache: does not enter the run key

  lab::SpecimenScale scale() const;  // gauge and smaller side
  double d_mean() const;
  nlohmann::json to_json() const;    // everything that defines a run (cache_dir left out)
};

BaseSpec default_base(const std::string& test);

// A base with one knob set. resolution: a value >= 1 is the number of mean diameters across the
// smaller side (d_mean = side / value), a value < 1 is d_mean in metres.
struct RunConfig {
  BaseSpec spec;  // with the knob applied
  Knob knob = Knob::loading_speed;
  double value = 0;
  std::uint64_t seed = 1;

  double strain_rate() const { return spec.settings.loading_speed / spec.scale().gauge; }
  nlohmann::json to_json() const;
};

// Validates the value (InputError naming the knob and its range). loading: a lab.loading name
// for the run (a loading_speed study may compare controls); empty keeps the base's.
RunConfig apply_knob(const BaseSpec& base, Knob knob, double value, std::uint64_t seed,
                     const std::string& loading = "");

using Runner = std::function<lab::LabResult(const RunConfig&)>;

// The real lab test, one thread, plus cpu_s (CPU seconds of the process during the test: the
// cost that a loaded machine does not inflate) and sample_generated_in_run. Generates the
// sample into the cache first (when the base has a cache_dir) so that the wall and CPU times
// are those of the test, not of making the packing.
lab::LabResult run_lab_test(const RunConfig& c);

}  // namespace dem::converge
