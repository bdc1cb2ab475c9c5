#include "cluster/server.hpp"

#include <chrono>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <thread>

#include "common/format.hpp"
#include "store/run_queue.hpp"
#include "store/run_result_codec.hpp"

namespace dem::cluster {

namespace {

using Clock = std::chrono::steady_clock;

std::string read_whole(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the artifact " + p.string() + " to send it");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

Message wait_from_coordinator(Transport& t, double poll_s) {
  for (;;) {
    if (auto m = t.poll(0)) return std::move(*m);
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
}

}  // namespace

int serve(Transport& transport, const Handler& handler, const ServeOptions& options) {
  if (transport.rank() == 0) throw std::logic_error("cluster: rank 0 coordinates, it does not serve");
  int served = 0;
  for (;;) {
    Message m = wait_from_coordinator(transport, options.poll_interval_s);
    if (m.tag == kStop) return served;
    if (m.tag == kCancel) continue;  // for a run that has already ended
    if (m.tag != kWork) throw std::runtime_error("cluster: rank 0 sent an unexpected message (tag " + std::to_string(m.tag) + ")");
    const nlohmann::json work = nlohmann::json::from_cbor(m.bytes);

    bool cancelled = false, stopping = false;
    auto last_sent = Clock::now() - std::chrono::hours(1);
    const auto progress = [&](const Progress& p) {
      if (auto c = transport.poll(0)) {
        if (c->tag == kCancel) cancelled = true;
        if (c->tag == kStop) stopping = cancelled = true;  // rank 0 is leaving: stop, then return
      }
      if (cancelled || (options.stop && options.stop->load()))
        throw store::RunInterrupted("interrupted at x = " + format_number(p.x, 4) + "; the next sweep runs it again");
      if (std::chrono::duration<double>(Clock::now() - last_sent).count() >= options.progress_interval_s) {
        transport.send(0, kProgress, encode_progress(p));
        last_sent = Clock::now();
      }
    };
    try {
      ServedRun run = handler(work, progress);
      for (const auto& f : run.files) {
        transport.send(0, kFile, encode_file(f.relative, read_whole(f.source)));
        std::error_code ec;
        std::filesystem::remove(f.source, ec);
      }
      transport.send(0, kResult, store::encode_run_result(run.result));
    } catch (const store::RunInterrupted& e) {
      transport.send(0, kInterrupted, e.what());
    } catch (const std::exception& e) {
      transport.send(0, kFailed, *e.what() ? e.what() : "run failed (exception without a message)");
    }
    ++served;
    if (stopping) return served;
  }
}

}  // namespace dem::cluster
