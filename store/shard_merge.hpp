#pragma once
// `study merge`: the runs of shard databases (`study sweep --shard I/N --db shard-I.sqlite`,
// for job arrays and for nodes that cannot reach the results folder) combined into one results
// database. Idempotent by run key: a run already complete in the target is left as it is, so
// merging a shard twice changes nothing. A complete shard run is recorded through the same
// claim-and-complete path as a run computed here (one transaction each; an interrupted merge
// resumes); a run the shard did not finish is queued in the target, so that `study list` shows
// it and `study sweep` on the target runs it. Artifact files below a shard's folder are copied to
// the same place below the target's folder.
//
// Every shard is checked before anything is written: this study's schema version,
// only sweep campaigns, and the same campaigns (name, spec hash) and code identity (the model
// version and build, and the revision) in every shard; a campaign the target already holds
// must have the same code version there. Anything else is refused (dem::InputError) naming the
// shard and what differs.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "store/results_db.hpp"

namespace dem::store {

struct ShardMergeReport {
  std::string shard;
  std::int64_t added = 0;       // complete in the shard, now complete in the target
  std::int64_t already = 0;     // complete in the target before
  std::int64_t incomplete = 0;  // not complete in the shard: queued in the target if new
  std::int64_t busy = 0;        // held by a live worker in the target: left to it
  double wall_s = 0;            // reading the shard and recording its runs
};

// target_path: opened (created if missing, migrated if older) only after every shard passed.
std::vector<ShardMergeReport> merge_shards(const std::string& target_path, const std::vector<std::string>& shards,
                                           double stale_after_s);

}  // namespace dem::store
