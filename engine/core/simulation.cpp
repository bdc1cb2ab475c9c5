#include "engine/core/simulation.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>
#include <thread>

#include "common/errors.hpp"
#include "common/format.hpp"
#include "engine/core/history_carry.hpp"
#include "engine/core/neighbour_search.hpp"

#include <omp.h>

namespace dem {

namespace {
std::string fmt(double v) { return format_number(v); }

void validate(const SimulationSettings& s) {
  if (!(s.dt > 0)) throw InputError("time step 'dt' = " + fmt(s.dt) + " s: allowed > 0");
  if (!(s.local_damping >= 0 && s.local_damping < 1))
    throw InputError("'local_damping' = " + fmt(s.local_damping) + ": allowed 0 <= damping < 1");
  if (!(s.skin > 0)) throw InputError("Verlet 'skin' = " + fmt(s.skin) + " m: allowed > 0");
  if (!(s.thickness > 0)) throw InputError("'thickness' L = " + fmt(s.thickness) + " m: allowed > 0");
  if (s.health_interval < 1) throw InputError("'health_interval' must be >= 1 step");
  if (!(s.threads >= 1 && s.threads <= 1024)) throw InputError("'threads' = " + std::to_string(s.threads) + ": allowed 1 to 1024");
}

void validate(const Particles& p) {
  if (p.size() == 0) throw InputError("the scene has no particles");
  for (std::size_t k = 0; k < p.size(); ++k)
    if (!(p.radius[k] > 0) || !(p.mass[k] > 0) || !std::isfinite(p.x[k]) || !std::isfinite(p.y[k]))
      throw InputError("particle " + std::to_string(p.id[k]) + ": radius and mass must be > 0 and the position finite");
}
}  // namespace

template <class F>
decltype(auto) Simulation::with_law(F&& f) {
  return std::visit(
      [&](auto& law) -> decltype(auto) {
        using Law = std::decay_t<decltype(law)>;
        return f(law, std::get<typename Law::History>(history_));
      },
      law_);
}

template <class F>
decltype(auto) Simulation::with_law(F&& f) const {
  return std::visit(
      [&](const auto& law) -> decltype(auto) {
        using Law = std::decay_t<decltype(law)>;
        return f(law, std::get<typename Law::History>(history_));
      },
      law_);
}

Simulation::Simulation(Particles particles, Domain domain, ContactLaw law, SimulationSettings settings)
    : particles_(std::move(particles)), domain_(domain), law_(std::move(law)), settings_(settings) {
  validate(settings_);
  validate(particles_);
  history_ = empty_history(law_);
  external_.resize(particles_.size());
  check_time_step();
  setup();
}

namespace {
// Why a saved state cannot be resumed under `law`, or "" when it can.
std::string inconsistency(const SimulationState& s, const ContactLaw& law) {
  const std::size_t n = s.particles.size();
  const Particles& p = s.particles;
  for (std::size_t size : {p.y.size(), p.vx.size(), p.vy.size(), p.theta.size(), p.omega.size(), p.fx.size(),
                           p.fy.size(), p.torque.size(), p.radius.size(), p.mass.size(), p.inertia.size(), p.id.size(),
                           p.group.size(), s.external.fx.size(), s.external.fy.size(), s.external.torque.size(),
                           s.kicks.velocity.size(), s.kicks.spin.size(), s.damping_work.size(), s.x_ref.size(),
                           s.y_ref.size()})
    if (size != n) return "per-particle arrays of different lengths";
  if (s.wall_active.size() != s.walls.size() || s.wall_ref.size() != s.walls.size()) return "wall arrays of different lengths";
  const PairTopology& t = s.pairs;
  const std::size_t m = t.size();
  if (t.j.size() != m || t.shift_x.size() != m || t.shift_y.size() != m || t.i_begin.size() != n + 1 ||
      t.j_begin.size() != n + 1 || t.j_pairs.size() != m || t.slots.size() != n * t.width)
    return "a pair list of inconsistent lengths";
  for (std::size_t k = 0; k < m; ++k)
    if (t.i[k] < 0 || t.j[k] <= t.i[k] || static_cast<std::size_t>(t.j[k]) >= n) return "a pair of unknown particles";
  for (std::int32_t slot : t.slots)
    if ((slot >= 0 ? static_cast<std::size_t>(slot) : static_cast<std::size_t>(~slot)) > m) return "a pair slot out of range";
  for (std::int32_t k : t.j_pairs)
    if (k < 0 || static_cast<std::size_t>(k) >= m) return "a pair index out of range";
  if (s.pair_forces.fx.size() != m + 1 || s.pair_forces.fy.size() != m + 1 || s.pair_forces.shear.size() != m + 1 ||
      s.pair_forces.moment.size() != m + 1)
    return "pair forces of another length than the pair list";
  if (s.history.index() != empty_history(law).index()) return "the history of another contact law";
  std::string why;
  std::visit(
      [&](const auto& h) {
        std::decay_t<decltype(h)>::for_each_array(h, [&](const auto& a) {
          if (a.size() != m) why = "a pair history of another length than the pair list";
        });
      },
      s.history);
  if (!why.empty()) return why;
  const WallContacts& w = s.wall_contacts;
  if (w.particle.size() != w.size() || w.shear.size() != w.size() || w.moment.size() != w.size())
    return "wall contact arrays of different lengths";
  for (std::size_t k = 0; k < w.size(); ++k)
    if (w.wall[k] < 0 || static_cast<std::size_t>(w.wall[k]) >= s.walls.size() || w.particle[k] < 0 ||
        static_cast<std::size_t>(w.particle[k]) >= n)
      return "a wall contact of an unknown wall or particle";
  for (const AppliedLoad& l : s.loads)
    if (l.id < 0 || static_cast<std::size_t>(l.id) >= n) return "a load on an unknown particle";
  return "";
}
}  // namespace

Simulation::Simulation(SimulationState state, ContactLaw law) : law_(std::move(law)) {
  if (const std::string why = inconsistency(state, law_); !why.empty())
    throw InputError("a saved simulation state that cannot be resumed: " + why);
  validate(state.settings);
  particles_ = std::move(state.particles);
  domain_ = state.domain;
  settings_ = state.settings;
  walls_ = std::move(state.walls);
  wall_active_.assign(state.wall_active.begin(), state.wall_active.end());
  wall_ref_ = std::move(state.wall_ref);
  loads_ = std::move(state.loads);
  pairs_ = std::move(state.pairs);
  history_ = std::move(state.history);
  pair_forces_ = std::move(state.pair_forces);
  wall_contacts_ = std::move(state.wall_contacts);
  external_ = std::move(state.external);
  kicks_ = std::move(state.kicks);
  damping_work_ = std::move(state.damping_work);
  x_ref_ = std::move(state.x_ref);
  y_ref_ = std::move(state.y_ref);
  rebuild_due_ = state.rebuild_due;
  step_ = state.step;
  time_ = state.time;
  rebuilds_ = state.rebuilds;
  ledger_ = state.ledger;
  last_balance_ = state.last_balance;
  have_balance_ = state.have_balance;
  failures_ = std::move(state.failures);
}

SimulationState Simulation::state() const {
  SimulationState s;
  s.particles = particles_;
  s.domain = domain_;
  s.settings = settings_;
  s.walls = walls_;
  s.wall_active.assign(wall_active_.begin(), wall_active_.end());
  s.wall_ref = wall_ref_;
  s.loads = loads_;
  s.pairs = pairs_;
  s.history = history_;
  s.pair_forces = pair_forces_;
  s.wall_contacts = wall_contacts_;
  s.external = external_;
  s.kicks = kicks_;
  s.damping_work = damping_work_;
  s.x_ref = x_ref_;
  s.y_ref = y_ref_;
  s.rebuild_due = rebuild_due_;
  s.step = step_;
  s.time = time_;
  s.rebuilds = rebuilds_;
  s.ledger = ledger_;
  s.last_balance = last_balance_;
  s.have_balance = have_balance_;
  s.failures = failures_;
  return s;
}

std::size_t Simulation::add_wall(Wall w) {
  validate(w);
  walls_.push_back(std::move(w));
  wall_active_.push_back(true);
  wall_ref_.push_back(walls_.back().a);
  external_.any = true;
  check_time_step();
  setup();
  return walls_.size() - 1;
}

void Simulation::set_load(std::int32_t id, Vec2 force, double torque) {
  if (id < 0 || static_cast<std::size_t>(id) >= particles_.size())
    throw InputError("load on particle " + std::to_string(id) + ": no such particle");
  std::erase_if(loads_, [id](const AppliedLoad& l) { return l.id == id; });
  if (force.norm() > 0 || torque != 0) loads_.push_back({id, force, torque});
  external_.any = true;
  setup();  // F_n must include the load before the next half kick
}

std::size_t Simulation::wall_index(const std::string& name) const {
  for (std::size_t k = 0; k < walls_.size(); ++k)
    if (walls_[k].name == name) return k;
  throw InputError("no wall named '" + name + "'");
}

void Simulation::remove_wall(std::size_t k) {
  wall_active_.at(k) = false;
  walls_[k].force = Vec2::Zero();
  walls_[k].torque = 0.0;
  walls_[k].contacts = 0;
  walls_[k].velocity = Vec2::Zero();
  walls_[k].servo.reset();
  setup();
}

PairStepInput Simulation::pair_input(bool update_history) const {
  return PairStepInput{particles_, pairs_, domain_, settings_.dt, time_, step_, settings_.thickness, update_history};
}

// Builds the pair lists and evaluates the forces of the current state without moving
// anything, so that the state is a consistent full step. Called whenever the scene changes.
void Simulation::setup() {
  rebuild();
  evaluate_forces(false);
  run_pass({true, false, false});
  have_balance_ = false;
}

void Simulation::rebuild() {
  Particles& p = particles_;
  // Fold per-particle damping work into the ledger (in index order) before any reordering.
  for (double& wk : damping_work_) {
    ledger_.damping += wk;
    wk = 0.0;
  }
  damping_work_.resize(p.size(), 0.0);
  // A pair that carries state (an intact bond) must stay listed whatever its gap: the search
  // reaches past the largest such gap when it exceeds the skin (a bond installed across a wide
  // gap, or one stretched far before it fails).
  const double search_skin = std::max(settings_.skin, 1.1 * persisting_gap());
  wrap_positions(p, domain_);
  double r_max = 0.0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  const double cutoff = 2.0 * r_max + search_skin;
  CellGrid grid;
  grid.build(p, domain_, cutoff);

  std::vector<std::int32_t> remap;
  const bool reorder = settings_.resort_every > 0 && rebuilds_ % settings_.resort_every == 0;
  if (reorder) {
    const std::vector<std::int32_t> order = cell_order(grid);
    remap.resize(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) remap[static_cast<std::size_t>(order[k])] = static_cast<std::int32_t>(k);
    p.permute(order);
    grid.build(p, domain_, cutoff);
  }
  const std::vector<std::int32_t>* map = reorder ? &remap : nullptr;

  // The new list and history go into the spare buffers, which then swap with the current ones:
  // rebuilds reuse memory rather than fault in fresh pages.
  find_pairs(p, domain_, grid, search_skin, spare_pairs_, settings_.threads);
  with_law([&](auto&, auto& history) {
    using History = std::decay_t<decltype(history)>;
    if (!std::holds_alternative<History>(spare_history_)) spare_history_ = History{};
    auto& carried = std::get<History>(spare_history_);
    carry_history(pairs_, history, map, spare_pairs_, carried, settings_.threads);
    std::swap(history, carried);
  });
  std::swap(pairs_, spare_pairs_);
  pair_forces_.resize(pairs_.size());
  rebuild_wall_contacts(p, walls_, wall_active_, settings_.skin, wall_contacts_, map);

  kicks_.compute(p, settings_.dt);
  x_ref_ = p.x;
  y_ref_ = p.y;
  for (std::size_t k = 0; k < walls_.size(); ++k) wall_ref_[k] = walls_[k].a;
  ++rebuilds_;
  rebuild_due_ = false;
}

double Simulation::persisting_gap() const {
  double gap = 0.0;
  with_law([&](const auto&, const auto& history) {
    const Particles& p = particles_;
    for (std::size_t k = 0; k < pairs_.size(); ++k) {
      if (!history.must_persist(k)) continue;
      const std::int32_t a = pairs_.i[k], b = pairs_.j[k];
      const double dx = p.x[a] - (p.x[b] + pairs_.shift_x[k]), dy = p.y[a] - (p.y[b] + pairs_.shift_y[k]);
      gap = std::max(gap, std::sqrt(dx * dx + dy * dy) - p.radius[a] - p.radius[b]);
    }
  });
  return gap;
}

std::vector<double> Simulation::pair_gaps(const std::function<bool(std::int32_t, std::int32_t)>& filter) const {
  std::vector<double> gaps;
  const Particles& p = particles_;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const std::int32_t a = pairs_.i[k], b = pairs_.j[k];
    if (filter && !filter(p.id[a], p.id[b])) continue;
    const double dx = p.x[a] - (p.x[b] + pairs_.shift_x[k]), dy = p.y[a] - (p.y[b] + pairs_.shift_y[k]);
    gaps.push_back(std::sqrt(dx * dx + dy * dy) - p.radius[a] - p.radius[b]);
  }
  std::sort(gaps.begin(), gaps.end());
  return gaps;
}

void Simulation::evaluate_forces(bool update_history) {
  apply_external_forces(update_history);
  compute_pair_forces(update_history);
  merge_tallies();
}

// Loads and walls: forces into the external arrays, servo updates, and their work.
void Simulation::apply_external_forces(bool update_history) {
  if (!loads_.empty()) {
    const auto index = particles_.index_of_id();
    for (const AppliedLoad& l : loads_) {
      const auto q = static_cast<std::size_t>(index[static_cast<std::size_t>(l.id)]);
      external_.fx[q] += l.force.x();
      external_.fy[q] += l.force.y();
      external_.torque[q] += l.torque;
      // A constant force does exactly F . dt v_{n+1/2} of work over the step.
      if (update_history)
        ledger_.external_work += settings_.dt * (l.force.x() * particles_.vx[q] + l.force.y() * particles_.vy[q] +
                                                 l.torque * particles_.omega[q]);
    }
  }
  if (walls_.empty()) return;
  const WallDissipation d = compute_wall_forces(particles_, walls_, wall_contacts_, settings_.dt, update_history,
                                                external_.fx, external_.fy, external_.torque);
  ledger_.friction += d.friction;
  ledger_.rolling += d.rolling;
  for (std::size_t k = 0; k < walls_.size(); ++k) {
    if (!wall_active_[k]) continue;
    Wall& w = walls_[k];
    const Vec2 before = w.velocity;
    update_servo(w, settings_.thickness, settings_.dt);
    // Work on the particles: F_n . dt (v_{n-1/2} + v_{n+1/2}) / 2 telescopes to the
    // trapezoidal work that velocity Verlet conserves.
    if (update_history) ledger_.external_work += -w.force.dot(0.5 * settings_.dt * (before + w.velocity));
  }
}

void Simulation::compute_pair_forces(bool update_history) {
  const std::size_t n = particles_.size();
  const std::size_t n_blocks = (n + kBlock - 1) / kBlock;
  block_tallies_.assign(n_blocks, PairStepTally{});
  const PairStepInput in = pair_input(update_history);
  const int threads = settings_.threads;
  with_law([&](const auto& law, auto& history) {
#pragma omp parallel for schedule(static) num_threads(threads) if (n_blocks > 1 && threads > 1)
    for (std::int64_t b = 0; b < static_cast<std::int64_t>(n_blocks); ++b) {
      const std::size_t q0 = static_cast<std::size_t>(b) * kBlock, q1 = std::min(n, q0 + kBlock);
      law.compute(in, history, pair_forces_, static_cast<std::size_t>(pairs_.i_begin[q0]),
                  static_cast<std::size_t>(pairs_.i_begin[q1]), block_tallies_[static_cast<std::size_t>(b)]);
    }
  });
}

void Simulation::merge_tallies() {
  for (const PairStepTally& t : block_tallies_) {
    ledger_.friction += t.friction_dissipated;
    ledger_.rolling += t.rolling_dissipated;
    ledger_.bond += t.bond_dissipated;
    failures_.insert(failures_.end(), t.failures.begin(), t.failures.end());
  }
}

bool Simulation::pair_moments() const {
  return std::visit([](const auto& law) { return std::decay_t<decltype(law)>::has_moment; }, law_);
}

PassInputs Simulation::pass_inputs() {
  Particles& p = particles_;
  return PassInputs{&pairs_,
                    &pair_forces_,
                    external_.fx.data(),
                    external_.fy.data(),
                    external_.torque.data(),
                    external_.any,
                    kicks_.velocity.data(),
                    kicks_.spin.data(),
                    p.radius.data(),
                    x_ref_.data(),
                    y_ref_.data(),
                    p.fx.data(), p.fy.data(), p.torque.data(), damping_work_.data(), settings_.dt,
                    settings_.local_damping};
}

void Simulation::run_pass(PassMode mode) {
  const PassInputs c = pass_inputs();
  const Kinematics state = Kinematics::of(particles_);
  const std::size_t n = particles_.size();
  const std::size_t n_blocks = (n + kBlock - 1) / kBlock;
  const bool moments = pair_moments();
  double moved = 0.0;
  const int threads = settings_.threads;
#pragma omp parallel for schedule(static) reduction(max : moved) num_threads(threads) if (n_blocks > 1 && threads > 1)
  for (std::int64_t b = 0; b < static_cast<std::int64_t>(n_blocks); ++b) {
    const std::size_t q0 = static_cast<std::size_t>(b) * kBlock;
    moved = std::max(moved, integrate_range(c, mode, moments, state, q0, std::min(n, q0 + kBlock)));
  }
  if (mode.initial) after_drift(moved);
}

namespace {
// Set by a thread of the fused step once all its pair forces are written.
struct alignas(64) PairLoopsDone {
  std::atomic<bool> flag{false};
  void wait() const {
    for (int spins = 0; !flag.load(std::memory_order_acquire); ++spins)
      if (spins > 1000) std::this_thread::yield();  // oversubscribed: let the writer run
  }
};

// Particles [q0, q1) after their gathers (pair force sums fx, fy, tq from q0 on): the rest of
// the fused pass as one vectorised loop, the same operations as integrate_particle, so the same
// bits. The pass and the kinematics come by value: their pointers are then loop-invariant (read
// through references, which a store might alias, they made GCC gather and scatter). Out of line
// so that tests/engine/check_vectorised.sh sees each instantiation.
template <bool kExternal, bool kDamping>
[[gnu::noinline]] double advance_block(const PassInputs c, const Kinematics s, const double* __restrict fx,
                                       const double* __restrict fy, const double* __restrict tq, std::size_t q0,
                                       std::size_t q1) {
  double moved = 0.0;
#pragma omp simd reduction(max : moved)
  for (std::size_t q = q0; q < q1; ++q)
    moved = std::max(moved, advance_particle<true, true, true, kExternal, kDamping>(c, q, s, fx[q - q0], fy[q - q0],
                                                                                      tq[q - q0]));
  return moved;
}

// The fused step over fixed particle blocks: each thread takes a contiguous run of blocks and,
// block by block, computes the pairs whose first particle is in the block, then integrates the
// block's particles while their data are still in cache. A particle's pairs as j come from
// earlier blocks; where those belong to another thread, the particle waits (below).
// The update is in place: a pair (i < j) reads only particles of its own block or later ones,
// so an integrated particle is never read again in this step, except by an earlier thread's
// pairs, and exactly those particles are deferred until the earlier threads have finished their
// pair loops (a flag per thread, not a barrier: the deferred work overlaps their last blocks).
template <bool kMoments, bool kExternal, class Law, class History>
double fused_blocks(const Law& law, History& history, const PairStepInput& in, PairForces& forces,
                    const PairTopology& pairs, std::vector<PairStepTally>& tallies, const PassInputs& c,
                    const Kinematics& state, std::size_t n, std::size_t block, ThreadSplit& split) {
  const std::size_t n_blocks = tallies.size();
  double moved = 0.0;
  std::vector<PairLoopsDone> done(split.threads());
#pragma omp parallel num_threads(static_cast<int>(split.threads())) reduction(max : moved) if (split.threads() > 1)
  {
    const double start = omp_get_wtime();
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
    // The runtime may give fewer threads than asked: then an even split.
    const bool as_planned = nt == split.threads();
    const std::size_t b0 = as_planned ? split.begin(t) : n_blocks * t / nt;
    const std::size_t b1 = as_planned ? split.begin(t + 1) : n_blocks * (t + 1) / nt;
    const std::int32_t first = static_cast<std::int32_t>(b0 * block);
    // Does particle q take a pair force from an earlier thread's pairs? (Its first pair as j
    // has the smallest i.) Never on the first thread.
    auto must_wait = [&](std::size_t q) {
      const std::int32_t u = pairs.j_begin[q];
      return u < pairs.j_begin[q + 1] && pairs.i[static_cast<std::size_t>(pairs.j_pairs[u])] < first;
    };
    std::vector<std::size_t> deferred;
    std::vector<double> sum_x(block), sum_y(block), sum_t(block);
    for (std::size_t b = b0; b < b1; ++b) {
      const std::size_t q0 = b * block, q1 = std::min(n, q0 + block);
      law.compute(in, history, forces, static_cast<std::size_t>(pairs.i_begin[q0]),
                  static_cast<std::size_t>(pairs.i_begin[q1]), tallies[b]);
      if (b + 1 == b1) done[t].flag.store(true, std::memory_order_release);
      bool any_wait = false;
      for (std::size_t q = q0; q < q1 && t > 0; ++q) any_wait = any_wait || must_wait(q);
      if (any_wait) {
        for (std::size_t q = q0; q < q1; ++q) {
          if (must_wait(q))
            deferred.push_back(q);
          else
            moved = std::max(moved, integrate_particle<true, true, true, kMoments, kExternal>(c, q, state));
        }
        continue;
      }
      // The gathers first, then the rest of the pass as one vectorised loop.
      for (std::size_t q = q0; q < q1; ++q) sum_pair_forces<kMoments>(c, q, sum_x[q - q0], sum_y[q - q0], sum_t[q - q0]);
      const double block_moved =
          c.local_damping > 0.0
              ? advance_block<kExternal, true>(c, state, sum_x.data(), sum_y.data(), sum_t.data(), q0, q1)
              : advance_block<kExternal, false>(c, state, sum_x.data(), sum_y.data(), sum_t.data(), q0, q1);
      moved = std::max(moved, block_moved);
    }
    if (b0 == b1) done[t].flag.store(true, std::memory_order_release);
    double waited = 0.0;
    if (!deferred.empty()) {
      const double wait_start = omp_get_wtime();
      for (std::size_t u = 0; u < t; ++u) done[u].wait();
      waited = omp_get_wtime() - wait_start;
    }
    for (std::size_t q : deferred)
      moved = std::max(moved, integrate_particle<true, true, true, kMoments, kExternal>(c, q, state));
    if (as_planned) split.record(t, omp_get_wtime() - start - waited);
  }
  return moved;
}
}  // namespace

void Simulation::fused_step() {
  apply_external_forces(true);
  const std::size_t n = particles_.size();
  const std::size_t n_blocks = (n + kBlock - 1) / kBlock;
  block_tallies_.assign(n_blocks, PairStepTally{});
  split_.reset(n_blocks, std::min<std::size_t>(static_cast<std::size_t>(settings_.threads), n_blocks));
  const PairStepInput in = pair_input(true);
  const PassInputs c = pass_inputs();
  const Kinematics state = Kinematics::of(particles_);
  const bool ext = external_.any;
  const double moved = with_law([&](const auto& law, auto& history) {
    using Law = std::decay_t<decltype(law)>;
    constexpr bool kMoments = Law::has_moment;
    return ext ? fused_blocks<kMoments, true>(law, history, in, pair_forces_, pairs_, block_tallies_, c, state, n, kBlock, split_)
               : fused_blocks<kMoments, false>(law, history, in, pair_forces_, pairs_, block_tallies_, c, state, n, kBlock,
                                               split_);
  });
  split_.end_step();
  merge_tallies();
  after_drift(moved);
}

void Simulation::after_drift(double max_displacement_sq) {
  move_walls();
  double wall_move = 0.0;
  for (std::size_t k = 0; k < walls_.size(); ++k)
    if (wall_active_[k]) wall_move = std::max(wall_move, (walls_[k].a - wall_ref_[k]).norm());
  const double particle_move = std::sqrt(max_displacement_sq);
  if (particle_move > 0.5 * settings_.skin || particle_move + wall_move > settings_.skin) rebuild_due_ = true;
}

void Simulation::move_walls() {
  const double dt = settings_.dt;
  for (std::size_t k = 0; k < walls_.size(); ++k) {
    if (!wall_active_[k]) continue;
    Wall& w = walls_[k];
    const Vec2 step = dt * w.velocity;
    w.a += step;
    w.b += step;
    w.displacement += step;
  }
}

void Simulation::advance(std::int64_t n) {
  std::int64_t done = 0;
  while (done < n) {
    const std::int64_t chunk = std::min<std::int64_t>(n - done, settings_.health_interval);
    run_pass({false, false, true});
    for (std::int64_t s = 0; s < chunk; ++s) {
      ++step_;
      time_ += settings_.dt;
      if (rebuild_due_) rebuild();
      if (s + 1 < chunk) {
        fused_step();
      } else {
        evaluate_forces(true);
        run_pass({true, true, false});
      }
    }
    done += chunk;
    health_check();
  }
}

void Simulation::health_check() {
  const Particles& p = particles_;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k]) || !std::isfinite(p.vx[k]) || !std::isfinite(p.vy[k]) ||
        !std::isfinite(p.omega[k]))
      throw SimulationError("non-finite state of particle " + std::to_string(p.id[k]) + " at step " +
                            std::to_string(step_) + " (t = " + fmt(time_) + " s): the integration is unstable " +
                            "(time step too large for the contact stiffness?)");
  }
  const EnergyLedger e = energy();
  const double balance = e.energy_balance();
  if (have_balance_) {
    const double gain = balance - last_balance_;
    const double scale = std::max({e.kinetic() + e.stored, std::fabs(e.external_work), 1e-300});
    if (gain > settings_.energy_jump_tolerance * scale) {
      std::size_t hot = 0;
      double hot_ke = -1;
      for (std::size_t k = 0; k < p.size(); ++k) {
        const double ke = p.mass[k] * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]);
        if (ke > hot_ke) { hot_ke = ke; hot = k; }
      }
      throw SimulationError("energy jumped by " + fmt(gain) + " J without work to explain it between step " +
                            std::to_string(step_ - settings_.health_interval) + " and step " + std::to_string(step_) +
                            " (t = " + fmt(time_) + " s), fastest particle " + std::to_string(p.id[hot]) + " at (" +
                            fmt(p.x[hot]) + ", " + fmt(p.y[hot]) + "): the integration is unstable");
    }
  }
  last_balance_ = balance;
  have_balance_ = true;
}

EnergyLedger Simulation::energy() const {
  EnergyLedger e = ledger_;
  for (double wk : damping_work_) e.damping += wk;
  const Particles& p = particles_;
  const double dtf = 0.5 * settings_.dt;
  e.kinetic_translational = e.kinetic_rotational = e.kinetic_leapfrog = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double m = p.mass[k], inertia = p.inertia[k];
    const double ax = dtf / m * p.fx[k], ay = dtf / m * p.fy[k], aw = dtf / inertia * p.torque[k];
    const double v2 = p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k], w2 = p.omega[k] * p.omega[k];
    e.kinetic_translational += 0.5 * m * v2;
    e.kinetic_rotational += 0.5 * inertia * w2;
    e.kinetic_leapfrog += 0.5 * m * (v2 - ax * ax - ay * ay) + 0.5 * inertia * (w2 - aw * aw);
  }
  const PairStepInput in = pair_input(false);
  e.stored = with_law([&](const auto& law, const auto& history) { return law.stored_energy(in, history); });
  e.stored += wall_stored_energy(p, walls_, wall_contacts_);
  return e;
}

double Simulation::critical_time_step() const {
  const Particles& p = particles_;
  const std::size_t n = p.size();
  // The stiffest contact of each particle: the law's (pair states included), then the walls.
  std::vector<double> kt(n, 0.0), kr(n, 0.0);
  const PairStepInput in = pair_input(false);
  with_law([&](const auto& law, const auto& history) { law.stiffness_bounds(in, history, kt, kr); });
  for (std::size_t q = 0; q < n; ++q) {
    const double r = p.radius[q];
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      if (!wall_active_[w]) continue;
      kt[q] = std::max(kt[q], walls_[w].contact.kn);
      kr[q] = std::max(kr[q], rotational_stiffness(walls_[w].contact, r, 2.0 * r));
    }
  }
  double dt = 1e300;
  for (std::size_t q = 0; q < n; ++q)
    dt = std::min({dt, std::sqrt(p.mass[q] / kt[q]), std::sqrt(p.inertia[q] / kr[q])});
  return dt;
}

void Simulation::check_time_step() const {
  const double critical = critical_time_step();
  if (settings_.dt > critical)
    throw SimulationError("time step " + fmt(settings_.dt) + " s exceeds the critical step " + fmt(critical) +
                          " s of the stiffest contact (min sqrt(m/k), sqrt(I/k_rot)); the explicit integration " +
                          "would be unstable: use a time-step factor <= 1 (default 0.2)");
}

void Simulation::set_time_step(double dt) {
  const double old = settings_.dt;
  settings_.dt = dt;
  try {
    validate(settings_);
    check_time_step();
  } catch (...) {
    settings_.dt = old;
    throw;
  }
  kicks_.compute(particles_, dt);
}

std::size_t Simulation::install_bonds(double max_gap, const std::function<bool(std::int32_t, std::int32_t)>& may_bond) {
  if (!(max_gap >= 0 && max_gap < settings_.skin))
    throw InputError("bond 'max_gap' = " + fmt(max_gap) + " m: allowed 0 <= max_gap < skin = " + fmt(settings_.skin));
  const Particles& p = particles_;
  const PairStepInput in = pair_input(false);
  const std::size_t count = with_law([&](const auto& law, auto& history) -> std::size_t {
    if constexpr (BondingLaw<std::decay_t<decltype(law)>>) {
      if (law.bonds_enabled())
        return law.install_bonds(in, history, max_gap,
                                 [&](std::int32_t a, std::int32_t b) { return may_bond(p.id[a], p.id[b]); });
    }
    throw InputError("bonds need the 'rock' contact law with bonds enabled");
  });
  check_time_step();
  setup();
  return count;
}

std::size_t Simulation::contact_count() const {
  const Particles& p = particles_;
  std::size_t count = 0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const std::int32_t a = pairs_.i[k], b = pairs_.j[k];
    const double dx = p.x[a] - (p.x[b] + pairs_.shift_x[k]);
    const double dy = p.y[a] - (p.y[b] + pairs_.shift_y[k]);
    const double rs = p.radius[a] + p.radius[b];
    if (dx * dx + dy * dy < rs * rs) ++count;
  }
  return count;
}

std::size_t Simulation::bond_count(BondState s) const {
  return with_law([&](const auto& law, const auto& history) -> std::size_t {
    if constexpr (BondingLaw<std::decay_t<decltype(law)>>) return law.bond_count(history, s);
    return 0;
  });
}

double Simulation::max_bond_utilisation() const {
  const PairStepInput in = pair_input(false);
  return with_law([&](const auto& law, const auto& history) -> double {
    if constexpr (BondingLaw<std::decay_t<decltype(law)>>) return law.max_bond_utilisation(in, history);
    return 0.0;
  });
}

std::array<std::size_t, 5> Simulation::failure_counts() const {
  std::array<std::size_t, 5> counts{};
  for (const auto& f : failures_) ++counts[static_cast<std::size_t>(f.type)];
  return counts;
}

std::vector<ContactSnapshot> Simulation::contacts() const {
  std::vector<ContactSnapshot> out;
  const Particles& p = particles_;
  with_law([&](const auto& law, const auto& history) {
    for (std::size_t k = 0; k < pairs_.size(); ++k) {
      const std::int32_t a = pairs_.i[k], b = pairs_.j[k];
      const double dx = p.x[a] - (p.x[b] + pairs_.shift_x[k]);
      const double dy = p.y[a] - (p.y[b] + pairs_.shift_y[k]);
      const double dist = std::sqrt(dx * dx + dy * dy);
      ContactSnapshot c;
      c.i = a;
      c.j = b;
      c.overlap = p.radius[a] + p.radius[b] - dist;
      law.describe_pair(history, k, c);
      if (c.overlap <= 0 && c.bond == BondState::none) continue;
      c.normal = Vec2(dx / dist, dy / dist);
      const double lever = p.radius[a] - 0.5 * c.overlap;
      c.point = Vec2(p.x[a], p.y[a]) - lever * c.normal;
      c.branch_x = dx;
      c.branch_y = dy;
      const Vec2 f(pair_forces_.fx[k], pair_forces_.fy[k]);
      c.fn = f.dot(c.normal);
      c.fs = pair_forces_.shear[k];
      c.m = pair_forces_.moment[k];
      out.push_back(c);
    }
  });
  return out;
}

}  // namespace dem
