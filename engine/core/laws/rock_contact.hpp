#pragma once
// The cemented-rock contact: the particle contact of Jiang, Yu & Harris (2005) in parallel
// with the weathered bond of the paper (F = F^b + F^p for N, S and M, section 2).
//
// The pair loop has two paths. A vectorised path handles the common case: particle contacts
// (elastic or sliding) and intact bonds that are safely inside the strength envelope, tested
// against a cheap lower bound of the envelope. Pairs it cannot settle (a bond that may fail,
// a broken bond) are flagged and recomputed exactly, in order, by a scalar path that records
// failures as events.
#include <cstdint>
#include <functional>
#include <vector>

#include "engine/core/contact_snapshot.hpp"
#include "engine/core/pair_step.hpp"
#include "engine/core/laws/bond.hpp"
#include "engine/core/laws/particle_contact.hpp"

namespace dem {

struct RockContactParams {
  ParticleContactParams particle;
  BondParams bond;
};

// Per-pair state, structure of arrays. Orientation-odd fields (moments) flip sign when the
// pair's order (i, j) is swapped.
struct RockHistory {
  // particle contact
  std::vector<double> shear_p;   // F_s^p, shear force on i along t = (-n_y, n_x)
  std::vector<double> moment_p;  // M^p, rolling moment on i (odd)
  // bond
  std::vector<BondState> state;
  std::vector<double> overlap0;  // u_n0, overlap when the bond formed (negative for a gap)
  std::vector<double> shear_b;   // F_s^b
  std::vector<double> moment_b;  // M^b (odd)
  std::vector<double> kn_b, ks_b, km_b, r_cb, r_tb;
  std::vector<double> inv_shear_scale, inv_rolling_scale;  // 1/(0.34 (B/D) R_cb), 1/(0.1 B R_cb)

  void resize(std::size_t n);
  void copy_entry(std::size_t dst, const RockHistory& src, std::size_t s, bool flip);
  bool must_persist(std::size_t k) const {
    return state[k] != BondState::none || shear_p[k] != 0.0 || moment_p[k] != 0.0;
  }
  BondConstants bond_constants(std::size_t k) const;
  // f(array) for every per-pair array (checkpoints save them in this order).
  template <class H, class F>
  static void for_each_array(H& h, F&& f) {
    f(h.shear_p), f(h.moment_p), f(h.state), f(h.overlap0), f(h.shear_b), f(h.moment_b);
    f(h.kn_b), f(h.ks_b), f(h.km_b), f(h.r_cb), f(h.r_tb), f(h.inv_shear_scale), f(h.inv_rolling_scale);
  }
};

class RockContactLaw {
 public:
  using History = RockHistory;
  static constexpr const char* name = "rock";
  static constexpr bool has_moment = true;

  RockContactLaw(const RockContactParams& p, bool bonds_enabled);
  static RockContactLaw from_material(const RockContactParams& m, bool bonds) { return RockContactLaw(m, bonds); }
  const RockContactParams& params() const { return p_; }
  bool bonds_enabled() const { return bonds_; }

  // Forces of pairs [begin, end); the caller runs ranges in parallel.
  void compute(const PairStepInput& in, History& h, PairForces& out, std::size_t begin, std::size_t end,
               PairStepTally& tally) const;
  double stored_energy(const PairStepInput& in, const History& h) const;
  // The particle contact against the biggest particle, plus the stiffest bond of each particle
  // (critical time step, MODEL-NOTES).
  void stiffness_bounds(const PairStepInput& in, const History& h, std::vector<double>& kt, std::vector<double>& kr) const;
  // Bond state and bond forces of pair k (snap.overlap already set).
  void describe_pair(const History& h, std::size_t k, ContactSnapshot& snap) const;

  // Bonds every pair with gap <= max_gap whose particles pass `may_bond`; returns the count.
  std::size_t install_bonds(const PairStepInput& in, History& h, double max_gap,
                            const std::function<bool(std::int32_t, std::int32_t)>& may_bond) const;
  std::size_t bond_count(const History& h, BondState s) const;
  // The largest bond_utilisation over the intact bonds at the current geometry (0 without).
  double max_bond_utilisation(const PairStepInput& in, const History& h) const;

 private:
  template <bool kBonds, bool kRolling>
  void run(const PairStepInput& in, History& h, PairForces& out, std::size_t begin, std::size_t end,
           PairStepTally& tally) const;

  RockContactParams p_;
  bool bonds_;
};

}  // namespace dem
