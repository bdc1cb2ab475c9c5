// A simulation saved between steps and resumed in a new object (through the byte form a
// checkpoint file holds) goes on bit for bit as the one that never stopped: bonds breaking,
// walls under servo and at a prescribed speed, an applied load, neighbour rebuilds and
// particle reordering included, and on another thread count.
#include <catch2/catch.hpp>

#include <memory>

#include "engine/core/state_codec.hpp"
#include "test_scenes.hpp"

using namespace dem;

namespace {

// The bonded scene of the determinism test, with a servo wall, a moving wall, a fixed one and a load.
std::unique_ptr<Simulation> bonded_box(int threads) {
  double box = 0;
  auto sim = testing::bonded_scene_3000(threads, &box);
  Wall piston = make_wall("piston", Vec2(-0.01, box + 0.5e-3), Vec2(box + 0.01, box + 0.5e-3), Vec2(0, 0));
  piston.servo = WallServo{2e6, box, 1.0, 0.5};
  sim->add_wall(piston);
  Wall side = make_wall("side", Vec2(-0.5e-3, -0.01), Vec2(-0.5e-3, box + 0.01), Vec2(1, 0));
  side.velocity = Vec2(1.0, 0);
  sim->add_wall(side);
  sim->add_wall(make_wall("floor", Vec2(-0.01, -0.5e-3), Vec2(box + 0.01, -0.5e-3), Vec2(0, 1)));
  sim->set_load(7, Vec2(0.5, -2.0), 1e-4);
  return sim;
}

// The saved bytes; the thread count (which never changes a result) as on one thread.
std::string bytes_of(const Simulation& sim) {
  SimulationState s = sim.state();
  s.settings.threads = 1;
  ByteWriter out;
  write_state(out, s);
  return out.take();
}

std::unique_ptr<Simulation> resumed(const std::string& bytes, int threads) {
  ByteReader in(bytes, "checkpoint");
  SimulationState s = read_state(in);
  REQUIRE(in.done());
  s.settings.threads = threads;
  return std::make_unique<Simulation>(std::move(s), testing::particle_law(1.0, 1.5, true));
}

void require_same(const Simulation& a, const Simulation& b) {
  const Particles &p = a.particles(), &q = b.particles();
  CHECK(p.id == q.id);
  CHECK(p.x == q.x);
  CHECK(p.y == q.y);
  CHECK(p.vx == q.vx);
  CHECK(p.vy == q.vy);
  CHECK(p.theta == q.theta);
  CHECK(p.omega == q.omega);
  CHECK(p.fx == q.fx);
  CHECK(p.torque == q.torque);
  const EnergyLedger e = a.energy(), f = b.energy();
  CHECK(e.stored == f.stored);
  CHECK(e.friction == f.friction);
  CHECK(e.damping == f.damping);
  CHECK(e.bond == f.bond);
  CHECK(e.external_work == f.external_work);
  CHECK(a.step() == b.step());
  CHECK(a.time() == b.time());
  CHECK(a.rebuilds() == b.rebuilds());
  REQUIRE(a.walls().size() == b.walls().size());
  for (std::size_t k = 0; k < a.walls().size(); ++k) {
    CHECK(a.wall(k).a == b.wall(k).a);
    CHECK(a.wall(k).velocity == b.wall(k).velocity);
    CHECK(a.wall(k).force == b.wall(k).force);
    CHECK(a.wall(k).displacement == b.wall(k).displacement);
  }
  REQUIRE(a.failures().size() == b.failures().size());
  for (std::size_t k = 0; k < a.failures().size(); ++k) {
    CHECK(a.failures()[k].step == b.failures()[k].step);
    CHECK(a.failures()[k].id_i == b.failures()[k].id_i);
    CHECK(a.failures()[k].fn == b.failures()[k].fn);
  }
  CHECK(bytes_of(a) == bytes_of(b));
}

}  // namespace

TEST_CASE("a simulation resumed from its saved state continues bit for bit", "[checkpoint]") {
  auto whole = bonded_box(1);
  auto first = bonded_box(1);
  whole->advance(1700);
  first->advance(700);
  const std::string saved = bytes_of(*first);
  const std::size_t failures_at_save = first->failures().size();
  first.reset();  // the process that saved it is gone
  auto second = resumed(saved, 2);
  second->advance(1000);
  // The stretch after the save saw bonds break, rebuilds and reorders (resort_every = 2).
  REQUIRE(whole->failures().size() > failures_at_save);
  REQUIRE(whole->rebuilds() > 4);
  require_same(*whole, *second);
}

TEST_CASE("a saved state reads back to the same bytes", "[checkpoint]") {
  auto sim = bonded_box(1);
  sim->advance(300);
  const std::string saved = bytes_of(*sim);
  CHECK(bytes_of(*resumed(saved, 1)) == saved);
}

TEST_CASE("a cut, foreign or inconsistent saved state is refused", "[checkpoint]") {
  auto sim = bonded_box(1);
  sim->advance(100);
  const std::string saved = bytes_of(*sim);
  SECTION("cut") {
    const std::string cut = saved.substr(0, 6);  // inside the first count
    ByteReader in(cut, "checkpoint");
    CHECK_THROWS_WITH(read_state(in), Catch::Contains("checkpoint: the buffer ends inside"));
  }
  SECTION("an array longer than the rest") {
    const std::string cut = saved.substr(0, saved.size() / 2);
    ByteReader in(cut, "checkpoint");
    CHECK_THROWS_WITH(read_state(in), Catch::Contains("count") && Catch::Contains("is more than the buffer holds"));
  }
  SECTION("not a state") {
    ByteReader in("not a saved simulation", "checkpoint");
    CHECK_THROWS_WITH(read_state(in), Catch::Contains("wrong header"));
  }
  SECTION("under another contact law") {
    ByteReader in(saved, "checkpoint");
    CHECK_THROWS_WITH(Simulation(read_state(in), HookeHistoryLaw(HookeHistoryParams{})),
                      Catch::Contains("the history of another contact law"));
  }
  SECTION("a pair of unknown particles") {
    SimulationState s = sim->state();
    s.pairs.j[0] = static_cast<std::int32_t>(s.particles.size());
    CHECK_THROWS_WITH(Simulation(std::move(s), testing::particle_law(1.0, 1.5, true)),
                      Catch::Contains("a pair of unknown particles"));
  }
  SECTION("a pair history shorter than the pair list") {
    SimulationState s = sim->state();
    std::get<RockHistory>(s.history).shear_b.pop_back();
    CHECK_THROWS_WITH(Simulation(std::move(s), testing::particle_law(1.0, 1.5, true)),
                      Catch::Contains("a pair history of another length"));
  }
}
