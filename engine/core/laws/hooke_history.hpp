#pragma once
// LAMMPS pair style gran/hooke/history with gamma_n = gamma_t = 0 (no damping), as defined
// for benchmark scene A in ../shared/bench/README.md. Used to validate the engine digit for
// digit against LAMMPS and for the speed benchmark. Operations follow LAMMPS's order.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "engine/core/contact_snapshot.hpp"
#include "engine/core/laws/rock_contact.hpp"
#include "engine/core/pair_step.hpp"

namespace dem {

struct HookeHistoryParams {
  double kn = 3.0e8;  // normal stiffness (N/m)
  double kt = 1.2e8;  // tangential stiffness (N/m)
  double mu = 1.0;    // Coulomb friction
};

// Tangential history vector xi of every pair (zero when not touching).
struct HookeHistory {
  std::vector<double> xi_x, xi_y;
  void resize(std::size_t n) {
    xi_x.assign(n, 0.0);
    xi_y.assign(n, 0.0);
  }
  void copy_entry(std::size_t dst, const HookeHistory& src, std::size_t s, bool flip) {
    const double sign = flip ? -1.0 : 1.0;
    xi_x[dst] = sign * src.xi_x[s];
    xi_y[dst] = sign * src.xi_y[s];
  }
  bool must_persist(std::size_t k) const { return xi_x[k] != 0.0 || xi_y[k] != 0.0; }
  // f(array) for every per-pair array (checkpoints save them in this order).
  template <class H, class F>
  static void for_each_array(H& h, F&& f) {
    f(h.xi_x);
    f(h.xi_y);
  }
};

class HookeHistoryLaw {
 public:
  using History = HookeHistory;
  static constexpr const char* name = "hooke";
  static constexpr bool has_moment = false;

  explicit HookeHistoryLaw(const HookeHistoryParams& p) : p_(p) {}
  // The particle contact's k_n, k_s and mu; no rolling resistance, no bonds.
  static HookeHistoryLaw from_material(const RockContactParams& m, bool) {
    return HookeHistoryLaw(HookeHistoryParams{m.particle.kn, m.particle.ks, m.particle.mu});
  }
  const HookeHistoryParams& params() const { return p_; }

  // Forces of pairs [begin, end); the caller runs ranges in parallel.
  void compute(const PairStepInput& in, History& h, PairForces& out, std::size_t begin, std::size_t end,
               PairStepTally& tally) const;
  double stored_energy(const PairStepInput& in, const History& h) const;
  // k_n, and k_t at lever r: the stiffest contact of each particle (critical time step).
  void stiffness_bounds(const PairStepInput& in, const History&, std::vector<double>& kt, std::vector<double>& kr) const {
    for (std::size_t q = 0; q < in.particles.size(); ++q) {
      const double r = in.particles.radius[q];
      kt[q] = std::max(kt[q], p_.kn);
      kr[q] = std::max(kr[q], p_.kt * r * r);
    }
  }
  // No pair state beyond the contact forces.
  void describe_pair(const History&, std::size_t, ContactSnapshot&) const {}

 private:
  HookeHistoryParams p_;
};

}  // namespace dem
