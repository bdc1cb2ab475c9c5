#pragma once
// Engine scene files (docs/scene-file.md): a JSON description of a plain DEM run (particles
// from a file or a jittered lattice, a material, a contact law, walls, time step, stop
// criterion, CSV/VTK output), as opposed to the lab scenes of `dem run` (keys test/seeds/...).
// Parsing is strict: unknown keys and out-of-range values are InputError naming the field
// path, e.g. "walls[1].servo.target_stress".
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/core/simulation.hpp"
#include "engine/lab/micro_params.hpp"

namespace dem::scene {

struct LatticeSpec {
  double width = 0, height = 0;  // m; the lattice fills [0, width] x [0, height]
  double d_min = 0, d_max = 0;   // diameters ~ U[d_min, d_max] (m)
  std::uint64_t seed = 1;
};

struct WallSpec {
  std::string name;
  Vec2 a{0, 0}, b{0, 0}, inside{0, 0};
  Vec2 velocity{0, 0};
  std::optional<WallServo> servo;
};

struct EngineScene {
  std::string particle_file;             // set: read from this file (resolved path)
  std::optional<LatticeSpec> lattice;    // set: generated
  lab::MicroParams material;
  double thickness = 1.0;                // out-of-plane length L (m)
  double alpha = 0.0;                    // weathering of the bonds (fraction; the file gives percent)
  std::string law = "rock";             // a name of ContactLaws (engine/core/laws/contact_law.hpp)
  bool bonds = false;
  std::vector<WallSpec> walls;
  double local_damping = 0.7;
  std::optional<double> dt;              // seconds
  double dt_factor = 0.2;                // of the critical step, if dt is unset
  std::optional<double> skin;            // m; default 0.1 * mean diameter
  std::optional<std::int64_t> stop_steps;
  std::optional<double> stop_time;
  std::string csv;                       // empty: no CSV
  std::int64_t every = 100;
  std::string vtk;                       // empty: no VTK
  std::int64_t vtk_every = 0;            // 0: only the first and last state
};

// True when the JSON is an engine scene (it has a "particles" key), not a lab scene.
bool is_engine_scene(const nlohmann::json& j);

// Parses and validates. `context` prefixes messages (usually the file name); relative paths
// (particles.file, output.csv, output.vtk) are resolved against `base_dir` if not empty.
EngineScene parse_engine_scene(const nlohmann::json& j, const std::string& context = "scene",
                               const std::string& base_dir = "");

// The particles of the scene and the periodic box of its file, if any.
Particles make_particles(const EngineScene& s, std::optional<Domain>* periodic_box = nullptr);

// The deterministic jittered square lattice: cells of size d_max, one disk per cell, radius
// ~ U[d_min/2, d_max/2], centre jittered within the cell so that no two disks overlap.
void jittered_lattice(const LatticeSpec& l, double density, double thickness, Particles& out);

// Builds the simulation: particles, law, walls, bonds (if asked), then the time step.
std::unique_ptr<Simulation> build_simulation(const EngineScene& s);

// The CSV header (comma separated, no newline) and one row of the current state.
std::string csv_header(const Simulation& sim);
std::string csv_row(const Simulation& sim);

struct RunOptions {
  bool progress = true;  // progress on stderr
};

struct RunResult {
  std::size_t particles = 0;
  std::int64_t steps = 0;
  double time = 0, dt = 0, wall_s = 0;
  EnergyLedger energy;
  std::size_t contacts = 0, bonds = 0;
  std::int64_t csv_rows = 0;               // data rows written
  std::vector<std::string> vtk_files;
};

RunResult run_engine_scene(const EngineScene& s, const RunOptions& options = {});

// `dem run FILE` for an engine scene: parses (with micro-parameter overrides `sets`,
// "name=value"), runs, prints a one-line summary or (json) one JSON object on stdout.
int run_scene_command(const std::string& path, const nlohmann::json& j, const std::vector<std::string>& sets,
                      bool json);

}  // namespace dem::scene

namespace dem::cli {
// Reads FILE and runs it as an engine scene (scene::run_scene_command). Called by the `run`
// command of cli/lab_command.cpp when the file has a "particles" key.
int run_engine_scene_file(const std::string& path, const std::vector<std::string>& sets, bool json);
}  // namespace dem::cli
