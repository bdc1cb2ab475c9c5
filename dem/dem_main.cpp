// `dem`: the engine's command line. `dem lab ucs|brazilian` runs a virtual lab test over
// packing seeds; `dem converge` studies speed against accuracy (docs/speed-accuracy.md);
// `dem bench` times benchmark scene A (or B with --bonded).
#include <algorithm>
#include <cstdio>
#include <thread>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "common/paths.hpp"
#include "engine/bench/scene_a.hpp"
#include "dem/lab_command.hpp"
#include "engine/fields/vtk_writer.hpp"
#include "engine/lab/inputs_reference.hpp"
#include "dem/converge_command.hpp"
#include "common/cli_checks.hpp"
#include "common/cli_subcommand.hpp"
#include "common/code_identity.hpp"
#include "common/errors.hpp"
#include "engine/core/model_version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dem: 2D DEM engine for cemented soft rock"};
  app.require_subcommand(1);
  app.set_version_flag("--version", dem::version_text(dem::kModelVersion));

  auto* bench = app.add_subcommand("bench", "time benchmark scene A (or B, bonded) as ../shared/bench/README.md defines it");
  // The shipped quick variant of scene A, found from the project whatever the working directory;
  // the reference scene (30 000 disks) lives outside the project: --scene ../shared/bench/scene_30000.txt.
  std::string scene = dem::project_path("tests/data/scene_3000.txt").string();
  std::int64_t steps = 2000, warmup = 200;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool bonded = false, json = false;
  bench->add_option("--scene", scene,
                    "particle file with a periodic box header (default: the shipped 3000-disk variant; the reference: "
                    "../shared/bench/scene_30000.txt)")->check(CLI::ExistingFile);
  bench->add_option("--steps", steps, "timed steps")->check(dem::positive_number());
  bench->add_option("--warmup", warmup, "untimed steps before timing")->check(CLI::NonNegativeNumber);
  bench->add_option("--threads", threads, "threads of the simulation (default: all cores)")->check(CLI::Range(1, 1024));
  bench->add_flag("--bonded", bonded, "scene B: a paper bond at every initial contact");
  bench->add_flag("--json", json, "print one JSON object");

  auto* inputs = app.add_subcommand("inputs", "print the reference of every input field (docs/inputs.md), made from the schemas");
  std::string schema_dir;
  inputs->add_option("--json-schema", schema_dir, "write the JSON Schema files for editors into this folder instead");
  const auto lab = dem::cli::add_lab_command(app);
  const auto run = dem::cli::add_run_command(app);
  const auto converge = dem::cli::add_converge_command(app);

  if (argc > 1) {
    if (const auto message = dem::unknown_subcommand(app, argv[1])) {
      std::cerr << "dem: " << *message << "\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {  // every bad command line is exit code 2, as for bad input
    app.exit(e);
    return 2;
  }
  try {
    if (inputs->parsed()) {
      if (schema_dir.empty()) {
        std::cout << dem::lab::inputs_reference();
        return 0;
      }
      std::filesystem::create_directories(schema_dir);
      for (const auto& [name, doc] : dem::lab::input_json_schemas()) {
        const auto path = std::filesystem::path(schema_dir) / name;
        dem::write_file_atomically(path.string(), doc.dump(2) + "\n");
        std::cout << path.string() << "\n";
      }
      return 0;
    }
    if (const int rc = lab(); rc >= 0) return rc;
    if (const int rc = run(); rc >= 0) return rc;
    if (const int rc = converge(); rc >= 0) return rc;
    if (*bench) {
      const dem::BenchResult r = dem::run_bench(scene, steps, warmup, bonded, threads);
      if (json) {
        nlohmann::json j = {{"scene", bonded ? "B" : "A"}, {"particles", r.particles}, {"steps", r.steps},
                            {"threads", r.threads}, {"wall_s", r.wall_s},
                            {"particle_steps_per_s", r.particle_steps_per_s},
                            {"contact_steps_per_s", r.contact_steps_per_s}, {"contacts", r.contacts},
                            {"contacts_end", r.contacts_end}, {"neighbour_rebuilds", r.rebuilds}};
        std::cout << j.dump() << "\n";
      } else {
        std::printf("scene %s: %zu particles, %lld steps, %d threads: %.3f s, %.3e particle-steps/s, "
                    "%.3e contact-steps/s, contacts %zu -> %zu, %lld rebuilds\n",
                    bonded ? "B" : "A", r.particles, static_cast<long long>(r.steps), r.threads, r.wall_s,
                    r.particle_steps_per_s, r.contact_steps_per_s, r.contacts, r.contacts_end,
                    static_cast<long long>(r.rebuilds));
      }
    }
  } catch (const dem::InputError& e) {
    std::cerr << "dem: input error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "dem: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
