#pragma once
// Which contiguous run of particle blocks each thread takes in the fused step. It starts even
// and follows the measured speed of each thread, so that a core slowed by other work (or a
// slower core) gets fewer blocks and nobody waits long at the step's barrier. Moving the split
// never changes a result: pair forces, per-particle sums and per-block tallies are computed in
// a fixed order whoever computes them.
#include <cstddef>
#include <vector>

namespace dem {

class ThreadSplit {
 public:
  // An even split of n_blocks over n_threads (at least one block each where possible); keeps
  // the current split if nothing changed.
  void reset(std::size_t n_blocks, std::size_t n_threads);
  std::size_t threads() const { return busy_.size(); }
  std::size_t blocks() const { return bounds_.empty() ? 0 : bounds_.back(); }
  // Thread t takes the blocks [begin(t), begin(t + 1)).
  std::size_t begin(std::size_t t) const { return bounds_[t]; }
  // Seconds thread t spent on its blocks in this step (not counting the wait).
  void record(std::size_t t, double seconds) { busy_[t] += seconds; }
  // Called once per step: every `window` steps the blocks are shared out in proportion to
  // each thread's measured blocks per second.
  void end_step();

  static constexpr std::size_t window = 20;

 private:
  std::vector<std::size_t> bounds_;  // size threads() + 1
  std::vector<double> busy_;
  std::size_t steps_ = 0;
};

}  // namespace dem
