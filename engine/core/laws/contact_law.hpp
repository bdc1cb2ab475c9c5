#pragma once
// What a contact law is, and the set of laws a scene can choose from.
//
// A law owns its per-pair history and everything that depends on its physics: the pair loop,
// the stored energy, the stiffness its contacts can reach (for the critical time step) and
// what a contact snapshot shows of a pair's state. Simulation dispatches once per call on the
// variant of ContactLaws, so each law's pair loop stays statically typed and vectorised.
//
// To add a law: write it to the ContactLawModel concept in its own file and add it to
// ContactLaws below; scene files then accept its `name`.
#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>
#include <variant>
#include <vector>

#include "engine/core/contact_snapshot.hpp"
#include "engine/core/laws/hooke_history.hpp"
#include "engine/core/laws/rock_contact.hpp"
#include "engine/core/pair_step.hpp"

namespace dem {

template <class L>
concept ContactLawModel = requires(const L law, typename L::History& h, const typename L::History& ch,
                                   const PairStepInput& in, PairForces& out, PairStepTally& tally, std::size_t k,
                                   std::vector<double>& kt, std::vector<double>& kr, ContactSnapshot& snap) {
  { L::name } -> std::convertible_to<std::string_view>;
  // The law of a scene's material (particle contact and bond parameters, bonds on or off).
  { L::from_material(RockContactParams{}, true) } -> std::same_as<L>;
  { L::has_moment } -> std::convertible_to<bool>;
  h.resize(k);
  h.copy_entry(k, ch, k, true);
  { ch.must_persist(k) } -> std::same_as<bool>;
  // Every per-pair array of the history, for checkpoints (simulation_state.hpp).
  L::History::for_each_array(h, [](auto&) {});
  L::History::for_each_array(ch, [](const auto&) {});
  law.compute(in, h, out, k, k, tally);
  { law.stored_energy(in, ch) } -> std::same_as<double>;
  // Raises kt (N/m) and kr (N m/rad) of every particle to the stiffest contact it can have
  // under this law, pair states (bonds) included: the law's part of the critical time step.
  law.stiffness_bounds(in, ch, kt, kr);
  // Fills the law-specific fields of the snapshot of pair k (bond state and forces).
  law.describe_pair(ch, k, snap);
};

// Laws that bond pairs at installation (the rock law).
template <class L>
concept BondingLaw = ContactLawModel<L> && requires(const L law, typename L::History& h, const typename L::History& ch,
                                                    const PairStepInput& in, BondState s) {
  { law.bonds_enabled() } -> std::same_as<bool>;
  { law.install_bonds(in, h, 0.0, std::function<bool(std::int32_t, std::int32_t)>{}) } -> std::same_as<std::size_t>;
  { law.bond_count(ch, s) } -> std::same_as<std::size_t>;
  { law.max_bond_utilisation(in, ch) } -> std::same_as<double>;
};

template <ContactLawModel... L>
struct ContactLawList {
  using Law = std::variant<L...>;
  using History = std::variant<typename L::History...>;
  static constexpr std::array<std::string_view, sizeof...(L)> names{L::name...};

  // The law called `name` for the material; nullopt for an unknown name.
  static std::optional<Law> make(std::string_view name, const RockContactParams& material, bool bonds) {
    std::optional<Law> out;
    ((name == L::name ? (void)(out = Law(L::from_material(material, bonds))) : (void)0), ...);
    return out;
  }
  // Whether the law called `name` can hold bonds.
  static bool bonds(std::string_view name) { return ((name == L::name && BondingLaw<L>) || ...); }
};

// Every law a scene can use, in the order scene files list them.
using ContactLaws = ContactLawList<HookeHistoryLaw, RockContactLaw>;
using ContactLaw = ContactLaws::Law;
using PairHistory = ContactLaws::History;

// The empty history of the law held by `law`.
inline PairHistory empty_history(const ContactLaw& law) {
  return std::visit([](const auto& l) -> PairHistory { return typename std::decay_t<decltype(l)>::History{}; }, law);
}

}  // namespace dem
