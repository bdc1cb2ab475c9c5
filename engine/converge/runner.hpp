#pragma once
// One convergence run: a lab test (UCS, Brazilian, direct shear) at the defaults with one knob
// changed. The runner is a function, so that tests inject a fake one.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "converge/convergence.hpp"
#include "lab/direct_shear.hpp"
#include "lab/lab_test.hpp"
#include "lab/micro_params.hpp"

namespace dem::converge {

// The scene at its default fidelity (docs/speed-accuracy.md): small specimens so that a study
// is cheap: UCS 2.5 x 5 cm (~1270 particles), Brazilian disk 2.5 cm (~470), direct shear
// 6 x 3.6 cm (~2000) with the paper's joint geometry scaled down.
struct BaseSpec {
  Scene scene = Scene::ucs;
  lab::MicroParams params;       // Table 1
  lab::LabSettings settings;     // lab defaults; cache_dir and threads do not enter the run key
  double width = 0.025, height = 0.05;  // UCS specimen (m)
  double diameter = 0.025;              // Brazilian disk (m)
  lab::DirectShearSpec shear;           // direct shear box (sizes.d_mean replaced by d_mean)
  double d_mean = 1.0e-3;               // m
  double size_ratio = 1.66;

  double smaller_side() const;  // UCS min(width, height), Brazilian diameter, shear min(width, height)
  double gauge() const;         // the length the loading speed strains: UCS height, Brazilian diameter, shear height
  nlohmann::json to_json() const;  // everything that defines a run (cache_dir and threads left out)
};

BaseSpec default_base(Scene scene);

// A base with one knob set. resolution: a value >= 1 is the number of mean diameters across the
// smaller side (d_mean = side / value), a value < 1 is d_mean in metres.
struct RunConfig {
  BaseSpec spec;  // with the knob applied
  Knob knob = Knob::loading_rate;
  double value = 0;
  std::uint64_t seed = 1;

  double strain_rate() const { return spec.settings.loading_speed / spec.gauge(); }
  nlohmann::json to_json() const;
};

// Validates the value (InputError naming the knob and its range).
RunConfig apply_knob(const BaseSpec& base, Knob knob, double value, std::uint64_t seed);

struct RunOutput {
  std::map<std::string, double> outcomes;  // the scene's outcomes of interest and peak_stress at least
  std::int64_t particles = 0, steps = 0;
  double wall_s = 0;
  std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>> series;  // name, (x, y) points
};

using Runner = std::function<RunOutput(const RunConfig&)>;

// The real lab test. UCS: E, nu, ucs; Brazilian: tensile, peak_force; shear: peak_stress,
// residual_stress, peak_displacement, cst_ratio, axis_share; all: peak_stress,
// crack_init_stress, bonds, cpu_s (CPU seconds of the process during the test: the cost that a
// loaded machine does not inflate; equal to the wall time on an idle core with one thread).
// Generates the sample into the cache first (when the base has a cache_dir) so that the wall
// and CPU times are those of the test, not of making the packing.
RunOutput run_lab_test(const RunConfig& c);

}  // namespace dem::converge
