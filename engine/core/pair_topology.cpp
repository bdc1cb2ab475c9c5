#include "pair_topology.hpp"

#include <algorithm>

namespace dem {

void PairTopology::build_index(std::size_t n_particles) {
  const std::size_t n_pairs = i.size();
  i_begin.assign(n_particles + 1, 0);
  j_begin.assign(n_particles + 1, 0);
  for (std::size_t k = 0; k < n_pairs; ++k) {
    ++i_begin[static_cast<std::size_t>(i[k]) + 1];
    ++j_begin[static_cast<std::size_t>(j[k]) + 1];
  }
  for (std::size_t p = 0; p < n_particles; ++p) {
    i_begin[p + 1] += i_begin[p];
    j_begin[p + 1] += j_begin[p];
  }
  j_pairs.resize(n_pairs);
  std::vector<std::int32_t> fill(j_begin.begin(), j_begin.end() - 1);
  for (std::size_t k = 0; k < n_pairs; ++k)
    j_pairs[static_cast<std::size_t>(fill[static_cast<std::size_t>(j[k])]++)] = static_cast<std::int32_t>(k);

  i_width = j_width = 0;
  for (std::size_t p = 0; p < n_particles; ++p) {
    i_width = std::max(i_width, static_cast<std::size_t>(i_begin[p + 1] - i_begin[p]));
    j_width = std::max(j_width, static_cast<std::size_t>(j_begin[p + 1] - j_begin[p]));
  }
  const auto pad = static_cast<std::int32_t>(n_pairs);
  i_slots.assign(n_particles * i_width, pad);
  j_slots.assign(n_particles * j_width, pad);
  for (std::size_t p = 0; p < n_particles; ++p) {
    for (std::int32_t k = i_begin[p]; k < i_begin[p + 1]; ++k) i_slots[p * i_width + static_cast<std::size_t>(k - i_begin[p])] = k;
    for (std::int32_t u = j_begin[p]; u < j_begin[p + 1]; ++u)
      j_slots[p * j_width + static_cast<std::size_t>(u - j_begin[p])] = j_pairs[static_cast<std::size_t>(u)];
  }
}

}  // namespace dem
