#include "cluster/coordinator.hpp"

#include <chrono>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "common/atomic_file.hpp"
#include "store/run_queue.hpp"
#include "store/run_result_codec.hpp"

namespace dem::cluster {

namespace {

// A relative path that stays below its root: no absolute path, no "..".
std::filesystem::path checked_relative(const std::string& text) {
  const std::filesystem::path p(text);
  if (text.empty() || p.is_absolute()) throw std::runtime_error("cluster: a sent file has no relative path ('" + text + "')");
  for (const auto& part : p)
    if (part == "..") throw std::runtime_error("cluster: a sent file's path leaves its folder ('" + text + "')");
  return p;
}

}  // namespace

Coordinator::Coordinator(Transport& transport, CoordinatorOptions options)
    : transport_(transport), options_(std::move(options)), busy_(static_cast<std::size_t>(transport.size()), false) {
  if (transport_.rank() != 0) throw std::logic_error("cluster: the coordinator runs on rank 0");
  if (transport_.size() == 1) options_.compute_locally = true;  // nobody else to compute
}

Coordinator::~Coordinator() {
  try {
    finish();
  } catch (...) {  // the job is ending anyway; MPI aborts a rank that is left waiting
  }
}

int Coordinator::slots() const { return transport_.size() - 1 + (options_.compute_locally ? 1 : 0); }

int Coordinator::acquire_slot() {
  std::lock_guard lock(slot_mutex_);
  for (std::size_t r = 1; r < busy_.size(); ++r)
    if (!busy_[r]) {
      busy_[r] = true;
      return static_cast<int>(r);
    }
  if (options_.compute_locally && !busy_[0]) {
    busy_[0] = true;
    return 0;
  }
  // The run queue has no more workers than slots, so a free slot always exists.
  throw std::logic_error("cluster: more runs at once than ranks");
}

void Coordinator::release_slot(int slot) {
  std::lock_guard lock(slot_mutex_);
  busy_[static_cast<std::size_t>(slot)] = false;
}

store::RunResult Coordinator::run(const nlohmann::json& work, const std::function<store::RunResult()>& local,
                                  const std::function<void(const Progress&)>& progress) {
  const int slot = acquire_slot();
  struct Release {
    Coordinator* c;
    int slot;
    ~Release() { c->release_slot(slot); }
  } release{this, slot};
  if (slot == 0) {
    {
      std::lock_guard lock(comm_mutex_);
      ++stats_.local_runs;
    }
    return local();
  }
  const std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(work);
  {
    std::lock_guard lock(comm_mutex_);
    transport_.send(slot, kWork, std::string_view(reinterpret_cast<const char*>(cbor.data()), cbor.size()));
    ++stats_.remote_runs;
    ++stats_.messages_sent;
    stats_.bytes_sent += static_cast<std::int64_t>(cbor.size());
  }
  return wait_for(slot, progress);
}

store::RunResult Coordinator::wait_for(int rank, const std::function<void(const Progress&)>& progress) {
  bool cancelled = false;
  std::string file_error;  // a sent file that could not be written fails the run, once the rank is done with it
  for (;;) {
    std::optional<Message> m;
    {
      std::lock_guard lock(comm_mutex_);
      if (!cancelled && options_.stop && options_.stop->load()) {
        transport_.send(rank, kCancel, {});
        ++stats_.messages_sent;
        cancelled = true;
      }
      m = transport_.poll(rank);
      if (m) {
        ++stats_.messages_received;
        stats_.bytes_received += static_cast<std::int64_t>(m->bytes.size());
      }
    }
    if (!m) {
      std::this_thread::sleep_for(std::chrono::duration<double>(options_.poll_interval_s));
      continue;
    }
    switch (m->tag) {
      case kProgress:
        if (progress) progress(decode_progress(m->bytes));
        break;
      case kFile:
        try {
          write_file(m->bytes);
        } catch (const std::exception& e) {
          if (file_error.empty()) file_error = e.what();
        }
        break;
      case kResult:
        if (!file_error.empty()) throw std::runtime_error(file_error);
        return store::decode_run_result(m->bytes);
      case kFailed: throw std::runtime_error(m->bytes + " (on rank " + std::to_string(rank) + ")");
      case kInterrupted: throw store::RunInterrupted(m->bytes + " (on rank " + std::to_string(rank) + ")");
      default:
        throw std::runtime_error("cluster: rank " + std::to_string(rank) + " sent an unexpected message (tag " +
                                 std::to_string(m->tag) + ")");
    }
  }
}

void Coordinator::write_file(std::string_view bytes) const {
  const auto [name, content] = decode_file(bytes);
  if (options_.file_root.empty()) throw std::runtime_error("cluster: a rank sent a file but rank 0 has no folder for them");
  const std::filesystem::path target = options_.file_root / checked_relative(name);
  std::filesystem::create_directories(target.parent_path());
  write_file_atomically(target.string(), content);
}

void Coordinator::finish() {
  std::lock_guard lock(comm_mutex_);
  if (finished_) return;
  finished_ = true;
  for (int r = 1; r < transport_.size(); ++r) {
    transport_.send(r, kStop, {});
    ++stats_.messages_sent;
  }
}

CoordinatorStats Coordinator::stats() const {
  std::lock_guard lock(comm_mutex_);
  return stats_;
}

}  // namespace dem::cluster
