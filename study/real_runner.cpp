// The one place where the study meets the engine's direct shear test.
#include "study/real_runner.hpp"

#include <omp.h>

#include <cstdio>
#include <filesystem>

#include "fields/snapshot_pictures.hpp"
#include "fields/vtk_writer.hpp"
#include "lab/direct_shear.hpp"

namespace dem::study {

namespace {

// The snapshots of Figs 6-9 at the labels the test asks for ("peak", "end"): VTK for ParaView
// and the four pictures with their 2x2 grid, as plan.field_dir/<label>_*.
lab::SnapshotHook snapshot_hook(const RunPlan& plan) {
  if (plan.field_dir.empty()) return {};
  char title[64];
  std::snprintf(title, sizeof title, "alpha = %g%%, seed %llu", plan.alpha_percent,
                static_cast<unsigned long long>(plan.seed));
  return [dir = plan.field_dir, prefix = std::string(title)](const Simulation& sim, const std::string& label) {
    const std::string stem = (std::filesystem::path(dir) / label).string();
    std::vector<std::string> paths = fields::write_snapshot_vtk(sim, stem).all();
    fields::PictureOptions options;
    options.title = prefix + ", " + label;
    for (auto& p : fields::write_snapshot_pictures(sim, stem, options)) paths.push_back(std::move(p));
    return paths;
  };
}

}  // namespace

ShearBackend engine_backend() {
  ShearBackend b;
  b.name = "dem::lab::run_direct_shear";
  // plan.setup.lab carries threads (1 when runs go in parallel, cores / runs otherwise) and
  // cache_dir (DB_DIR/cache/samples); plan.field_dir is DB_DIR/fields/CAMPAIGN/RUN_KEY with
  // --fields, else empty. plan.micro.contact.bond.alpha equals plan.setup.spec.alpha (fraction).
  // The progress callback may throw SweepInterrupted (SIGINT); run_direct_shear calls it
  // between advance() calls, outside OpenMP regions.
  b.run = [](const RunPlan& plan, const lab::ShearProgress& progress) {
    // This worker thread's OpenMP team, for the sample generation too (before the lab sets it).
    if (plan.setup.lab.threads > 0) omp_set_num_threads(plan.setup.lab.threads);
    return lab::run_direct_shear(plan.micro, plan.setup.spec, plan.setup.lab, plan.seed, progress,
                                 snapshot_hook(plan));
  };
  // At plan time, before the database is opened: the engine's own range checks.
  b.validate = [](const RunPlan& plan) {
    lab::validate(plan.setup.spec);
    lab::validate(plan.setup.lab);
  };
  return b;
}

}  // namespace dem::study
