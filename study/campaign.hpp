#pragma once
// A weathering study campaign (paper section 3.2 and 4): the base direct shear scene, where
// its micro-parameters come from, its seeds and its scales, read strictly from JSON; the sweep
// dimensions of the command line (`alpha=0,5,10,20 seed=1,2,3 ...`); and their Cartesian
// product as a list of run plans, each with its run key.
//
// Everything here is pure: nothing touches the results database, so bad input is rejected
// (dem::InputError naming the field and its allowed range) before anything is written.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lab/converged_settings.hpp"
#include "lab/direct_shear.hpp"
#include "lab/lab_test.hpp"
#include "lab/micro_params.hpp"

namespace dem::study {

// The default places, relative to the working directory (the project root).
inline constexpr const char* kDefaultCampaignFile = "campaigns/echelon-alpha.json";
inline constexpr const char* kDefaultParametersFile = "results/calibrated.json";
inline constexpr const char* kDefaultDbPath = "results/dem.sqlite";
inline constexpr const char* kScene = "direct_shear";

// What a direct shear run is made of besides micro-parameters and seed.
struct Scene {
  lab::DirectShearSpec spec;
  lab::LabSettings lab;
};

// One scalar field of the scene that a campaign file, a scale or a sweep dimension may set.
struct SceneField {
  std::string name;   // JSON / command-line name, e.g. "joint_length"
  std::string group;  // "spec" or "lab"
  std::string unit;   // "m", "Pa", "-", ...
  double lo, hi;      // allowed range
  bool lo_open, hi_open;
  bool integer;
  std::string doc;
  std::function<double(const Scene&)> get;
  std::function<void(Scene&, double)> set;

  std::string range_text() const;  // e.g. "0 < width <= 5 m"
  bool in_range(double v) const;
};

// The scene fields in documentation order (DirectShearSpec, then LabSettings).
const std::vector<SceneField>& scene_fields();
const SceneField* find_scene_field(const std::string& name);  // nullptr if unknown

// Sets a field after checking it is finite, integral where required and in range.
void set_scene_field(Scene& scene, const std::string& name, double value, const std::string& context);

// Checks the relations between fields (joints inside the sample, sample much larger than a
// particle, residual window shorter than the largest shear displacement).
void check_scene(const Scene& scene, const std::string& context);

// Every scene field as a JSON object of numbers, grouped {"spec": {...}, "lab": {...}}; the
// run-time settings (threads, cache and field directories) are not part of it.
nlohmann::json scene_json(const Scene& scene);

// Where the micro-parameters come from.
struct ParameterSource {
  enum class Kind { file, inline_object, table1 } kind = Kind::file;
  std::string path = kDefaultParametersFile;  // kind file
  nlohmann::json object;                      // kind inline_object
  bool explicit_path = false;                 // given on the command line: a missing file is an error
};

struct Campaign {
  std::string name = "echelon-alpha";
  std::string description;
  Scene base;                                 // struct defaults overridden by "spec" and "lab"
  ParameterSource parameters;
  std::vector<double> alpha = {0, 5, 10, 20}; // percent
  std::vector<std::int64_t> seeds = {1};
  std::map<std::string, nlohmann::json> scales;  // name -> object of spec-field overrides
  std::string default_scale;                  // empty: the base scene as is
  std::string source;                         // the file it came from (for messages)
  lab::GivenLabFields given;                  // lab fields (and spec.d_mean) the file set itself:
                                              // converged settings do not override them
};

// Strict reading: unknown fields, wrong types and out-of-range values throw InputError naming
// the field (e.g. "campaign campaigns/x.json: spec.void_ratio = 1.5 is out of range: allowed
// 0.1 < void_ratio < 1 (-)").
Campaign parse_campaign(const nlohmann::json& j, const std::string& source = "campaign");
Campaign load_campaign(const std::string& path);

// The base scene at a scale: the scale's fields override the base; when the scale sets the
// width but not joint_length (or residual_window), those are scaled by width / base width so
// that the joint geometry stays proportional. An empty name gives the base scene.
Scene scaled_scene(const Campaign& c, const std::string& scale);

// The micro-parameters (paper Table 1 names, micro_param_names()). A missing file named in the
// campaign falls back to Table 1 defaults and says so in *notice; a missing file given on the
// command line (explicit_path) is an error. A file may hold the object itself or an object with
// a "parameters" member (the calibrated set with its metadata).
struct ResolvedParameters {
  lab::MicroParams micro;
  std::string source;  // path, "inline" or "Table 1 defaults"
  std::string notice;  // non-empty when falling back
};
ResolvedParameters resolve_parameters(const ParameterSource& source);

// A sweep dimension: `name=v1,v2,...`. name is alpha (percent), seed, a scene field, or a
// micro-parameter (micro_param_names() except alpha).
struct Dimension {
  std::string name;
  std::vector<double> values;
};
Dimension parse_dimension(const std::string& text);
std::vector<Dimension> parse_dimensions(const std::vector<std::string>& texts);

// One run of the sweep, fully resolved.
struct RunPlan {
  std::size_t index = 0;       // position in the product (0-based)
  std::string run_key;         // stable_hash(scene + "\n" + params.dump())
  std::string scene = kScene;
  nlohmann::json params;       // what the key hashes; stored as the run's params_json
  Scene setup;                 // spec.alpha is the fraction alpha_percent / 100; lab.threads and
                               // lab.cache_dir are set by the sweep
  lab::MicroParams micro;      // contact.bond.alpha equals spec.alpha
  double alpha_percent = 0;
  std::uint64_t seed = 1;
  std::string scale;
  std::string field_dir;       // set by the sweep: where this run's VTK/PNG snapshots go ("" = none)
  std::vector<std::pair<std::string, double>> coordinates;  // the swept values, in product order
  std::string label() const;   // "alpha=10% seed=2 normal_stress=300000"
};

struct SweepRequest {
  std::vector<Dimension> dimensions;  // from the command line; alpha and seed default to the campaign's
  std::string scale;                  // empty: the campaign's default scale
  std::optional<std::string> parameters_file;  // --parameters
  // The converged direct shear settings (chosen-shear.json) for what the campaign leaves open;
  // nothing: the lab defaults. Sweep dimensions still override them per run.
  std::optional<lab::ConvergedSettings> converged;
};

struct SweepPlan {
  std::string campaign_name, scale, parameters_source, notice;
  std::vector<std::string> settings_notes;  // what the converged settings set, and why
  nlohmann::json campaign_spec;       // what identifies the campaign row (ensure_campaign)
  std::vector<Dimension> dimensions;  // in product order: alpha, the others as given, seed
  std::vector<RunPlan> runs;
};

// The run key of a scene with these params (the hashed text is scene + "\n" + params.dump()).
std::string run_key(const std::string& scene, const nlohmann::json& params);

// The Cartesian product of the dimensions, last dimension fastest. Every run is validated
// (alpha in [0, alpha_cri * 100), scene ranges and relations, micro-parameters; then
// `validate` if given, e.g. the engine's own checks). Runs with equal keys appear once.
using PlanValidator = std::function<void(const RunPlan&)>;
SweepPlan build_plan(const Campaign& campaign, const SweepRequest& request,
                     const std::string& code_version = DEM_CODE_VERSION, const PlanValidator& validate = {});

// The names a sweep dimension may take, for messages and `study fields`.
std::vector<std::string> dimension_names();

}  // namespace dem::study
