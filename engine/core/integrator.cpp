#include "engine/core/integrator.hpp"

namespace dem {

void KickFactors::compute(const Particles& p, double dt) {
  const double dtf = 0.5 * dt;
  velocity.resize(p.size());
  spin.resize(p.size());
  for (std::size_t q = 0; q < p.size(); ++q) {
    velocity[q] = dtf / p.mass[q];
    spin[q] = (dtf / 0.5) / (p.radius[q] * p.radius[q] * p.mass[q]);
  }
}

namespace {
template <bool kGather, bool kFinal, bool kInitial, bool kMoments, bool kExternal>
double range(const PassInputs& c, const Kinematics& s, std::size_t begin, std::size_t end) {
  double moved = 0.0;
  for (std::size_t q = begin; q < end; ++q)
    moved = std::max(moved, integrate_particle<kGather, kFinal, kInitial, kMoments, kExternal>(c, q, s));
  return moved;
}

template <bool kMoments, bool kExternal>
double by_mode(const PassInputs& c, PassMode m, const Kinematics& s, std::size_t b, std::size_t e) {
  if (m.gather && m.final && m.initial) return range<true, true, true, kMoments, kExternal>(c, s, b, e);
  if (m.gather && m.final) return range<true, true, false, kMoments, kExternal>(c, s, b, e);
  if (m.gather) return range<true, false, false, kMoments, kExternal>(c, s, b, e);
  if (m.initial) return range<false, false, true, kMoments, kExternal>(c, s, b, e);
  return range<false, true, false, kMoments, kExternal>(c, s, b, e);
}
}  // namespace

double integrate_range(const PassInputs& c, PassMode mode, bool pair_moments, const Kinematics& state,
                       std::size_t begin, std::size_t end) {
  const bool ext = c.any_external;
  if (pair_moments)
    return ext ? by_mode<true, true>(c, mode, state, begin, end) : by_mode<true, false>(c, mode, state, begin, end);
  return ext ? by_mode<false, true>(c, mode, state, begin, end) : by_mode<false, false>(c, mode, state, begin, end);
}

}  // namespace dem
