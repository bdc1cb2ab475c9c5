#include "runs/checkpoint_file.hpp"


#include "common/atomic_file.hpp"
#include "common/byte_codec.hpp"
#include "common/stable_hash.hpp"

namespace dem::runs {

namespace {
constexpr std::uint64_t kFileMagic = 0x3154504b434d4544;  // "DEMCKPT1"
}  // namespace

std::filesystem::path checkpoint_path(const std::filesystem::path& folder, const std::string& run_key) {
  return folder / (run_key + ".ckpt");
}

void write_checkpoint(const std::filesystem::path& path, const CheckpointOwner& owner, const std::string& payload) {
  ByteWriter header;
  header.put(kFileMagic);
  header.put_text(owner.run_key);
  header.put_text(owner.code);
  header.put(static_cast<std::uint64_t>(payload.size()));
  header.put_text(stable_hash(payload));
  std::string file = header.take();
  file += payload;
  std::filesystem::create_directories(path.parent_path());
  write_file_atomically(path.string(), file);
}

LoadedCheckpoint read_checkpoint(const std::filesystem::path& path, const CheckpointOwner& owner) {
  LoadedCheckpoint out;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return out;
  const std::optional<std::string> read = read_whole_file(path);
  if (!read) {
    out.refused = "it cannot be read";
    return out;
  }
  const std::string& file = *read;
  try {
    ByteReader r(file, "checkpoint " + path.string());
    if (r.get<std::uint64_t>("the header") != kFileMagic) r.fail("not a checkpoint file");
    if (r.get_text("the run key") != owner.run_key) r.fail("it belongs to another run");
    if (r.get_text("the code identity") != owner.code) r.fail("it was written by another build of the code");
    const auto size = r.get<std::uint64_t>("the payload size");
    const std::string checksum = r.get_text("the checksum");
    if (file.size() - r.position() != size)
      r.fail(file.size() - r.position() < size ? "it is cut short" : "it has bytes after its payload");
    std::string payload = file.substr(r.position());
    if (stable_hash(payload) != checksum) r.fail("its checksum does not match (damaged)");
    out.payload = std::move(payload);
  } catch (const std::exception& e) {
    out.refused = e.what();
  }
  return out;
}

}  // namespace dem::runs
