#pragma once
// Carries each surviving pair's history (shear spring, rolling spring, bond) from the old
// pair list to the new one at a neighbour rebuild. Pairs are matched by their two particles,
// not by list position, so history survives rebuilds and particle reordering. A pair whose
// order (i < j) flips after reordering has its orientation-odd fields negated.
//
// A History type provides: resize(n) (new entries zero), copy_entry(dst, src, s, flip),
// and must_persist(k) (true if dropping entry k would lose state, e.g. an intact bond).
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "pair_topology.hpp"

namespace dem {

inline std::uint64_t pair_key(std::int32_t a, std::int32_t b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

// `remap` maps old particle indices to new ones, or is null when the order is unchanged.
template <class History>
void carry_history(const PairTopology& old_pairs, const History& old_history,
                   const std::vector<std::int32_t>* remap, const PairTopology& new_pairs,
                   History& new_history) {
  struct Entry {
    std::uint64_t key;
    std::int32_t k;
    bool flip;
  };
  const std::size_t n_old = old_pairs.size();
  std::vector<Entry> entries(n_old);
  for (std::size_t k = 0; k < n_old; ++k) {
    std::int32_t a = old_pairs.i[k], b = old_pairs.j[k];
    if (remap) {
      a = (*remap)[static_cast<std::size_t>(a)];
      b = (*remap)[static_cast<std::size_t>(b)];
    }
    const bool flip = a > b;
    entries[k] = {flip ? pair_key(b, a) : pair_key(a, b), static_cast<std::int32_t>(k), flip};
  }
  if (remap) std::sort(entries.begin(), entries.end(), [](const Entry& u, const Entry& v) { return u.key < v.key; });

  auto dropped = [&](const Entry& e) {
    if (old_history.must_persist(static_cast<std::size_t>(e.k)))
      throw std::logic_error("neighbour rebuild lost the history of an active pair (old pair " +
                             std::to_string(e.k) + "): the Verlet skin is too small for the motion");
  };

  new_history.resize(new_pairs.size());
  std::size_t q = 0;
  for (std::size_t k = 0; k < new_pairs.size(); ++k) {
    const std::uint64_t key = pair_key(new_pairs.i[k], new_pairs.j[k]);
    while (q < n_old && entries[q].key < key) dropped(entries[q++]);
    if (q < n_old && entries[q].key == key) {
      new_history.copy_entry(k, old_history, static_cast<std::size_t>(entries[q].k), entries[q].flip);
      ++q;
    }
  }
  while (q < n_old) dropped(entries[q++]);
}

}  // namespace dem
