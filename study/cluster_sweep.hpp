#pragma once
// The ranks of a cluster sweep (`mpirun -np K study sweep ...`) other than rank 0: each builds
// the same plan from the same inputs, then runs the plan entries rank 0 hands it (by index,
// checked against the run key) with run_planned, and sends the results back. Artifacts go
// straight into the shared results folder, or, where the ranks cannot see rank 0's folder
// (--artifacts send), into a scratch folder here and then to rank 0 as files.
#include <atomic>
#include <filesystem>
#include <vector>

#include "cluster/transport.hpp"
#include "study/campaign.hpp"
#include "study/sweep.hpp"

namespace dem::study {

enum class ArtifactRoute { shared, send };

struct ServeSweepOptions {
  PlannedRunSite site;  // as on rank 0: field_root below db_dir
  ArtifactRoute artifacts = ArtifactRoute::shared;
  const std::atomic<bool>* stop = nullptr;
};

// Returns the number of runs served.
int serve_sweep(cluster::Transport& transport, const std::vector<RunPlan>& runs, const LabRunner& runner,
                const ServeSweepOptions& options);

// The plan entries of shard `index` (1-based) of `count`: every count-th run, starting at the
// index-th, so that each shard gets a share of every part of the campaign.
std::vector<RunPlan> shard_of(const std::vector<RunPlan>& runs, int index, int count);

}  // namespace dem::study
