#include "engine/core/state_codec.hpp"

#include <cstdint>

namespace dem {

namespace {

constexpr std::uint32_t kStateMagic = 0x53494d31;  // "SIM1"

void write_vec(ByteWriter& out, const Vec2& v) {
  out.put(v.x());
  out.put(v.y());
}
Vec2 read_vec(ByteReader& in, const char* item) {
  const double x = in.get<double>(item);
  return {x, in.get<double>(item)};
}

void write_particles(ByteWriter& out, const Particles& p) {
  for (const auto* a : {&p.x, &p.y, &p.vx, &p.vy, &p.theta, &p.omega, &p.fx, &p.fy, &p.torque, &p.radius, &p.mass,
                        &p.inertia})
    out.put_array(*a);
  out.put_array(p.id);
  out.put_array(p.group);
}
Particles read_particles(ByteReader& in) {
  Particles p;
  for (auto* a : {&p.x, &p.y, &p.vx, &p.vy, &p.theta, &p.omega, &p.fx, &p.fy, &p.torque, &p.radius, &p.mass, &p.inertia})
    *a = in.get_array<double>("particle arrays");
  p.id = in.get_array<std::int32_t>("particle ids");
  p.group = in.get_array<ParticleGroup>("particle groups");
  return p;
}

void write_settings(ByteWriter& out, const SimulationSettings& s) {
  for (double v : {s.dt, s.local_damping, s.skin, s.thickness, s.energy_jump_tolerance}) out.put(v);
  for (int v : {s.resort_every, s.health_interval, s.threads}) out.put(static_cast<std::int64_t>(v));
}
SimulationSettings read_settings(ByteReader& in) {
  SimulationSettings s;
  for (double* v : {&s.dt, &s.local_damping, &s.skin, &s.thickness, &s.energy_jump_tolerance}) *v = in.get<double>("settings");
  for (int* v : {&s.resort_every, &s.health_interval, &s.threads}) *v = static_cast<int>(in.get<std::int64_t>("settings"));
  return s;
}

void write_wall(ByteWriter& out, const Wall& w) {
  out.put_text(w.name);
  for (const Vec2* v : {&w.a, &w.b, &w.normal, &w.velocity, &w.force, &w.displacement}) write_vec(out, *v);
  out.put(w.servo.has_value());
  if (w.servo)
    for (double v : {w.servo->target_stress, w.servo->loaded_length, w.servo->max_speed, w.servo->relaxation}) out.put(v);
  for (double v : {w.contact.kn, w.contact.ks, w.contact.mu, w.contact.beta}) out.put(v);
  out.put(w.contact.rolling_radius);
  out.put(w.torque);
  out.put(static_cast<std::int64_t>(w.contacts));
}
Wall read_wall(ByteReader& in) {
  Wall w;
  w.name = in.get_text("a wall name");
  for (Vec2* v : {&w.a, &w.b, &w.normal, &w.velocity, &w.force, &w.displacement}) *v = read_vec(in, "a wall");
  if (in.get_bool("a wall servo")) {
    WallServo s;
    for (double* v : {&s.target_stress, &s.loaded_length, &s.max_speed, &s.relaxation}) *v = in.get<double>("a wall servo");
    w.servo = s;
  }
  for (double* v : {&w.contact.kn, &w.contact.ks, &w.contact.mu, &w.contact.beta}) *v = in.get<double>("a wall contact");
  w.contact.rolling_radius = in.get<RollingRadius>("a wall contact");
  w.torque = in.get<double>("a wall");
  w.contacts = static_cast<int>(in.get<std::int64_t>("a wall"));
  return w;
}

void write_pairs(ByteWriter& out, const PairTopology& t) {
  out.put_array(t.i);
  out.put_array(t.j);
  out.put_array(t.shift_x);
  out.put_array(t.shift_y);
  out.put_array(t.i_begin);
  out.put_array(t.j_begin);
  out.put_array(t.j_pairs);
  out.put(static_cast<std::uint64_t>(t.width));
  out.put_array(t.slots);
}
PairTopology read_pairs(ByteReader& in) {
  PairTopology t;
  for (auto* a : {&t.i, &t.j}) *a = in.get_array<std::int32_t>("the pair list");
  for (auto* a : {&t.shift_x, &t.shift_y}) *a = in.get_array<double>("the pair list");
  for (auto* a : {&t.i_begin, &t.j_begin, &t.j_pairs}) *a = in.get_array<std::int32_t>("the pair index");
  t.width = static_cast<std::size_t>(in.get<std::uint64_t>("the pair index"));
  t.slots = in.get_array<std::int32_t>("the pair slots");
  return t;
}

void write_history(ByteWriter& out, const PairHistory& h) {
  out.put(static_cast<std::uint64_t>(h.index()));
  std::visit([&](const auto& law_history) {
    std::decay_t<decltype(law_history)>::for_each_array(law_history, [&](const auto& a) { out.put_array(a); });
  }, h);
}
// The alternative of PairHistory with index `index`, default-constructed.
template <std::size_t... I>
PairHistory history_of_index(std::size_t index, std::index_sequence<I...>) {
  PairHistory h;
  ((index == I ? (void)h.emplace<I>() : (void)0), ...);
  return h;
}
PairHistory read_history(ByteReader& in) {
  const auto index = in.get<std::uint64_t>("the pair history");
  if (index >= std::variant_size_v<PairHistory>) in.fail("a pair history of an unknown contact law");
  PairHistory h = history_of_index(index, std::make_index_sequence<std::variant_size_v<PairHistory>>{});
  std::visit([&](auto& law_history) {
    std::decay_t<decltype(law_history)>::for_each_array(law_history, [&](auto& a) {
      a = in.get_array<typename std::decay_t<decltype(a)>::value_type>("the pair history");
    });
  }, h);
  return h;
}

void write_failure(ByteWriter& out, const BondFailure& f) {
  out.put(f.time);
  out.put(f.step);
  for (double v : {f.x, f.y, f.f, f.fn, f.fs, f.m}) out.put(v);
  out.put(f.id_i);
  out.put(f.id_j);
  out.put(f.type);
}
BondFailure read_failure(ByteReader& in) {
  BondFailure f;
  f.time = in.get<double>("a bond failure");
  f.step = in.get<std::int64_t>("a bond failure");
  for (double* v : {&f.x, &f.y, &f.f, &f.fn, &f.fs, &f.m}) *v = in.get<double>("a bond failure");
  f.id_i = in.get<std::int32_t>("a bond failure");
  f.id_j = in.get<std::int32_t>("a bond failure");
  f.type = in.get<BondFailureType>("a bond failure");
  return f;
}

}  // namespace

void write_state(ByteWriter& out, const SimulationState& s) {
  out.put(kStateMagic);
  write_particles(out, s.particles);
  out.put(s.domain.periodic_x);
  out.put(s.domain.periodic_y);
  for (double v : {s.domain.xlo, s.domain.xhi, s.domain.ylo, s.domain.yhi}) out.put(v);
  write_settings(out, s.settings);
  out.put(static_cast<std::uint64_t>(s.walls.size()));
  for (const Wall& w : s.walls) write_wall(out, w);
  out.put_array(s.wall_active);
  out.put(static_cast<std::uint64_t>(s.wall_ref.size()));
  for (const Vec2& v : s.wall_ref) write_vec(out, v);
  out.put(static_cast<std::uint64_t>(s.loads.size()));
  for (const AppliedLoad& l : s.loads) {
    out.put(l.id);
    write_vec(out, l.force);
    out.put(l.torque);
  }
  write_pairs(out, s.pairs);
  write_history(out, s.history);
  for (const auto* a : {&s.pair_forces.fx, &s.pair_forces.fy, &s.pair_forces.shear, &s.pair_forces.moment}) out.put_array(*a);
  const WallContacts& wc = s.wall_contacts;
  out.put_array(wc.wall);
  out.put_array(wc.particle);
  out.put_array(wc.shear);
  out.put_array(wc.moment);
  for (const auto* a : {&s.external.fx, &s.external.fy, &s.external.torque}) out.put_array(*a);
  out.put(s.external.any);
  out.put_array(s.kicks.velocity);
  out.put_array(s.kicks.spin);
  for (const auto* a : {&s.damping_work, &s.x_ref, &s.y_ref}) out.put_array(*a);
  out.put(s.rebuild_due);
  out.put(s.step);
  out.put(s.time);
  out.put(s.rebuilds);
  const EnergyLedger& e = s.ledger;
  for (double v : {e.kinetic_translational, e.kinetic_rotational, e.kinetic_leapfrog, e.stored, e.friction, e.rolling,
                   e.bond, e.damping, e.external_work})
    out.put(v);
  out.put(s.last_balance);
  out.put(s.have_balance);
  out.put(static_cast<std::uint64_t>(s.failures.size()));
  for (const BondFailure& f : s.failures) write_failure(out, f);
}

SimulationState read_state(ByteReader& in) {
  if (in.get<std::uint32_t>("the simulation state") != kStateMagic) in.fail("not a saved simulation state (wrong header)");
  SimulationState s;
  s.particles = read_particles(in);
  s.domain.periodic_x = in.get_bool("the domain");
  s.domain.periodic_y = in.get_bool("the domain");
  for (double* v : {&s.domain.xlo, &s.domain.xhi, &s.domain.ylo, &s.domain.yhi}) *v = in.get<double>("the domain");
  s.settings = read_settings(in);
  for (auto n = in.get_count("wall", 8); n > 0; --n) s.walls.push_back(read_wall(in));
  s.wall_active = in.get_array<std::uint8_t>("the active walls");
  for (auto n = in.get_count("wall reference", 16); n > 0; --n) s.wall_ref.push_back(read_vec(in, "a wall reference"));
  for (auto n = in.get_count("load", 28); n > 0; --n) {
    AppliedLoad l;
    l.id = in.get<std::int32_t>("a load");
    l.force = read_vec(in, "a load");
    l.torque = in.get<double>("a load");
    s.loads.push_back(l);
  }
  s.pairs = read_pairs(in);
  s.history = read_history(in);
  for (auto* a : {&s.pair_forces.fx, &s.pair_forces.fy, &s.pair_forces.shear, &s.pair_forces.moment})
    *a = in.get_array<double>("the pair forces");
  WallContacts& wc = s.wall_contacts;
  wc.wall = in.get_array<std::int32_t>("the wall contacts");
  wc.particle = in.get_array<std::int32_t>("the wall contacts");
  wc.shear = in.get_array<double>("the wall contacts");
  wc.moment = in.get_array<double>("the wall contacts");
  for (auto* a : {&s.external.fx, &s.external.fy, &s.external.torque}) *a = in.get_array<double>("the external forces");
  s.external.any = in.get_bool("the external forces");
  s.kicks.velocity = in.get_array<double>("the kick factors");
  s.kicks.spin = in.get_array<double>("the kick factors");
  for (auto* a : {&s.damping_work, &s.x_ref, &s.y_ref}) *a = in.get_array<double>("the rebuild references");
  s.rebuild_due = in.get_bool("the step counters");
  s.step = in.get<std::int64_t>("the step counters");
  s.time = in.get<double>("the step counters");
  s.rebuilds = in.get<std::int64_t>("the step counters");
  EnergyLedger& e = s.ledger;
  for (double* v : {&e.kinetic_translational, &e.kinetic_rotational, &e.kinetic_leapfrog, &e.stored, &e.friction,
                    &e.rolling, &e.bond, &e.damping, &e.external_work})
    *v = in.get<double>("the energy ledger");
  s.last_balance = in.get<double>("the energy ledger");
  s.have_balance = in.get_bool("the energy ledger");
  for (auto n = in.get_count("bond failure", 73); n > 0; --n) s.failures.push_back(read_failure(in));
  return s;
}

}  // namespace dem
