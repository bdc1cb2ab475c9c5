#pragma once
// A run's checkpoint on disk: the lab test's encoded state (lab::CheckpointHooks) behind a
// header that says whose it is and whether it is whole. Written atomically (a reader never
// sees half a file), checked on reading: the run key, the code that wrote it (only the same
// build resumes a run bit for bit), the payload's length and its checksum.
#include <filesystem>
#include <optional>
#include <string>

namespace dem::runs {

// The identity a checkpoint must carry: the run's key and the code identity (as JSON text).
struct CheckpointOwner {
  std::string run_key;
  std::string code;
};

// Writes `payload` to `path` atomically, creating its folder. std::runtime_error naming the path.
void write_checkpoint(const std::filesystem::path& path, const CheckpointOwner& owner, const std::string& payload);

struct LoadedCheckpoint {
  std::optional<std::string> payload;  // the saved state, when the file is whole and ours
  std::string refused;                 // why a file that exists cannot be used ("" when none exists or it is used)
};

// The payload of the checkpoint at `path`, if there is one and it belongs to `owner`.
LoadedCheckpoint read_checkpoint(const std::filesystem::path& path, const CheckpointOwner& owner);

// Where the run with this key keeps its checkpoint in `folder`.
std::filesystem::path checkpoint_path(const std::filesystem::path& folder, const std::string& run_key);

}  // namespace dem::runs
