#include "cluster/loopback_transport.hpp"

#include <stdexcept>
#include <string>

namespace dem::cluster {

class LoopbackJob::Endpoint final : public Transport {
 public:
  Endpoint(LoopbackJob& job, int rank) : job_(job), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return job_.size(); }
  int ranks_on_node() const override { return job_.size(); }
  void send(int to, int tag, std::string_view bytes) override {
    if (to < 0 || to >= job_.size()) throw std::out_of_range("loopback: no rank " + std::to_string(to));
    Box& box = *job_.boxes_[static_cast<std::size_t>(to)];
    std::lock_guard lock(box.mutex);
    box.messages.push_back({rank_, tag, std::string(bytes)});
  }
  std::optional<Message> poll(int from) override {
    Box& box = *job_.boxes_[static_cast<std::size_t>(rank_)];
    std::lock_guard lock(box.mutex);
    for (auto it = box.messages.begin(); it != box.messages.end(); ++it)
      if (from < 0 || it->source == from) {
        Message m = std::move(*it);
        box.messages.erase(it);
        return m;
      }
    return std::nullopt;
  }

 private:
  LoopbackJob& job_;
  int rank_;
};

LoopbackJob::LoopbackJob(int size) {
  if (size < 1) throw std::invalid_argument("loopback: a job has at least one rank");
  for (int r = 0; r < size; ++r) boxes_.push_back(std::make_unique<Box>());
  for (int r = 0; r < size; ++r) endpoints_.push_back(std::make_unique<Endpoint>(*this, r));
}

Transport& LoopbackJob::rank(int r) { return *endpoints_.at(static_cast<std::size_t>(r)); }

}  // namespace dem::cluster
