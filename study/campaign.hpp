#pragma once
// A study campaign (paper sections 3.2 and 4 for the weathering study): the lab test it runs
// (any test of the lab registry; the echelon-joint direct shear by default), its base spec and
// lab settings, where its micro-parameters come from, its alpha values, seeds and scales, read
// strictly from JSON; the sweep dimensions of the command line (`alpha=0,5,10,20 seed=1,2,3
// envelope=printed,closed ...`); and their Cartesian product as a list of run plans, each with
// its run key.
//
// Everything here is pure: nothing touches the results database, so bad input is rejected
// (dem::InputError naming the field and its allowed range) before anything is written.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/lab/converged_settings.hpp"
#include "engine/lab/lab_registry.hpp"
#include "engine/lab/lab_test.hpp"
#include "engine/lab/micro_params.hpp"

namespace dem::study {

// The default places: the shipped campaign in the source tree, results below the working directory.
std::string default_campaign_file();
inline constexpr const char* kDefaultParametersFile = "results/calibrated.json";
// `--parameters table1`: the paper's Table 1 as it stands, asked for by name.
inline constexpr const char* kTable1Parameters = "table1";
inline constexpr const char* kDefaultDbPath = "results/dem.sqlite";
inline constexpr const char* kDefaultTest = "direct_shear";

// What a run is made of besides micro-parameters and seed: the test's complete spec (its schema
// fields as JSON) and the lab settings.
struct Scene {
  std::string test = kDefaultTest;
  nlohmann::json spec;
  lab::LabSettings lab;
};

// Where a field named on the command line or in a scale belongs.
enum class FieldGroup { spec, lab, micro };
// The group of a field name for this test, or nothing if it is none of them.
std::optional<FieldGroup> field_group(const std::string& test, const std::string& name);

// Sets a spec or lab field (checked against its schema; the spec is completed again, so the
// relations between fields are checked too).
void set_scene_field(Scene& scene, const std::string& name, const nlohmann::json& value, const std::string& where);

// {"test", "spec": {...}, "lab": {...}}: what defines the scene in run keys and campaign rows.
nlohmann::json scene_json(const Scene& scene);

// Where the micro-parameters come from.
struct ParameterSource {
  enum class Kind { file, inline_object, table1 } kind = Kind::file;
  std::string path = kDefaultParametersFile;  // kind file
  nlohmann::json object;                      // kind inline_object
  bool explicit_path = false;                 // given on the command line (for messages)
  bool accept_unmet = false;                  // run on a calibration that did not meet its targets
};

struct Campaign {
  std::string name = "echelon-alpha";
  std::string description;
  Scene base;                                 // the test's defaults overridden by "spec" and "lab"
  ParameterSource parameters;
  std::vector<double> alpha = {0, 5, 10, 20}; // percent
  std::vector<std::int64_t> seeds = {1};
  std::map<std::string, nlohmann::json> scales;  // name -> object of spec-field overrides
  std::string default_scale;                  // empty: the base scene as is
  std::string source;                         // the file it came from (for messages)
  lab::GivenLabFields given;                  // lab fields (and spec d_mean) the file set itself:
                                              // converged settings do not override them
};

// Strict reading: unknown fields, wrong types and out-of-range values throw InputError naming
// the field (e.g. "campaign campaigns/x.json: spec: void_ratio = 1.5 is out of range: allowed
// 0.17 <= void_ratio <= 1").
Campaign parse_campaign(const nlohmann::json& j, const std::string& source = "campaign");
Campaign load_campaign(const std::string& path);

// The base scene at a scale: the scale's spec fields override the base. An empty name gives
// the base scene.
Scene scaled_scene(const Campaign& c, const std::string& scale);

// The micro-parameters (lab::micro_schema()). A file may hold the object itself or an object
// with a "parameters" member and the "calibration" metadata `calibrate` writes. Refused with
// InputError, so that no sweep runs on parameters nobody chose: a missing file (the campaign's
// or --parameters; Table 1 is asked for with --parameters table1), and a calibration whose
// targets were not met (unless accept_unmet; the notice then says so).
struct ResolvedParameters {
  lab::MicroParams micro;
  std::string source;  // path, "inline" or "Table 1 defaults"
  std::string notice;  // non-empty when running on an unmet calibration
};
ResolvedParameters resolve_parameters(const ParameterSource& source);

// A sweep dimension: `name=v1,v2,...`. name is alpha (percent), seed, a spec or lab field of the
// campaign's test, or a micro-parameter; values are numbers, or names for option fields.
struct Dimension {
  std::string name;
  std::vector<nlohmann::json> values;
};
Dimension parse_dimension(const std::string& text);
std::vector<Dimension> parse_dimensions(const std::vector<std::string>& texts);

// One run of the sweep, fully resolved.
struct RunPlan {
  std::size_t index = 0;       // position in the product (0-based)
  std::string run_key;         // stable_hash(scene + "\n" + params.dump())
  std::string scene;           // the database scene name of the test
  nlohmann::json params;       // what the key hashes; stored as the run's params_json
  Scene setup;                 // the spec's alpha is alpha_percent
  lab::MicroParams micro;
  double alpha_percent = 0;
  std::uint64_t seed = 1;
  std::string scale;
  std::string field_dir;       // set by the sweep: where this run's VTK/PNG snapshots go ("" = none)
  std::vector<std::pair<std::string, nlohmann::json>> coordinates;  // the swept values, in product order
  std::string label() const;   // "alpha=10% seed=2 normal_stress=300000"
};

struct SweepRequest {
  std::vector<Dimension> dimensions;  // from the command line; alpha and seed default to the campaign's
  std::string scale;                  // empty: the campaign's default scale
  std::optional<std::string> parameters_file;  // --parameters (kTable1Parameters: the paper's Table 1)
  bool accept_unmet = false;                    // --accept-unmet
  // The converged settings of the campaign's test (chosen-<test>.json) for what the campaign
  // leaves open; nothing: the lab defaults. Sweep dimensions still override them per run.
  std::optional<lab::ConvergedSettings> converged;
};

struct SweepPlan {
  std::string campaign_name, test, scale, parameters_source, notice;
  std::vector<std::string> settings_notes;  // what the converged settings set, and why
  nlohmann::json campaign_spec;       // what identifies the campaign row (ensure_campaign)
  std::vector<Dimension> dimensions;  // in product order: alpha, the others as given, seed
  std::vector<RunPlan> runs;
};

// The run key of a scene with these params (the hashed text is scene + "\n" + params.dump()).
std::string run_key(const std::string& scene, const nlohmann::json& params);

// The Cartesian product of the dimensions, last dimension fastest. Every run is validated by the
// test's own check (spec, lab settings, micro-parameters, alpha < alpha_critical) before
// anything is written. Runs with equal keys appear once.
SweepPlan build_plan(const Campaign& campaign, const SweepRequest& request, const std::string& code_version);

// The names a sweep dimension may take for this test, for messages and `study fields`.
std::vector<std::string> dimension_names(const std::string& test);

}  // namespace dem::study
