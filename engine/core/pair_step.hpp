#pragma once
// What a contact law's pair loop reads and reports in one force evaluation.
#include <cstdint>
#include <vector>

#include "domain.hpp"
#include "laws/bond.hpp"
#include "pair_topology.hpp"
#include "particles.hpp"

namespace dem {

// Pairs are processed in fixed chunks of this size; per-chunk tallies are combined in chunk
// order, so every sum is the same whatever the number of threads.
inline constexpr std::size_t kPairChunk = 2048;

struct PairStepInput {
  const Particles& particles;
  const PairTopology& pairs;
  const Domain& domain;
  double dt;
  double time;          // time of this evaluation
  std::int64_t step;    // step index of this evaluation
  double thickness;     // out-of-plane length L
  bool update_history;  // false for the set-up evaluation before the first move
};

// A bond failure, recorded where and when it happened (particle ids, not storage indices).
struct BondFailure {
  double time = 0;
  std::int64_t step = 0;
  double x = 0, y = 0;  // contact point
  std::int32_t id_i = 0, id_j = 0;
  BondFailureType type = BondFailureType::none;
  double f = 0;                 // stress ratio at failure
  double fn = 0, fs = 0, m = 0; // bond forces at failure (N, N, N m)
};

// Energy and events of one evaluation, summed over chunks in chunk order.
struct PairStepTally {
  double friction_dissipated = 0;  // Coulomb slip of particle contacts
  double rolling_dissipated = 0;   // rolling-limit slip of particle contacts
  double bond_dissipated = 0;      // stored bond energy released at failure, post-failure slip
  std::vector<BondFailure> failures;

  void add(const PairStepTally& o) {
    friction_dissipated += o.friction_dissipated;
    rolling_dissipated += o.rolling_dissipated;
    bond_dissipated += o.bond_dissipated;
    failures.insert(failures.end(), o.failures.begin(), o.failures.end());
  }
};

// Runs body(chunk_index, begin, end, tally) over fixed chunks of n items in parallel and
// returns the tallies combined in chunk order.
template <class Body>
PairStepTally for_each_chunk(std::size_t n, Body&& body) {
  const std::size_t n_chunks = (n + kPairChunk - 1) / kPairChunk;
  std::vector<PairStepTally> tallies(n_chunks);
// A single chunk runs on the calling thread: no fork/join for small scenes.
#pragma omp parallel for schedule(static) if (n_chunks > 1)
  for (std::int64_t c = 0; c < static_cast<std::int64_t>(n_chunks); ++c) {
    const std::size_t begin = static_cast<std::size_t>(c) * kPairChunk;
    const std::size_t end = std::min(n, begin + kPairChunk);
    body(begin, end, tallies[static_cast<std::size_t>(c)]);
  }
  PairStepTally total;
  for (const auto& t : tallies) total.add(t);
  return total;
}

}  // namespace dem
