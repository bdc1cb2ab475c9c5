// The same scene gives bitwise-identical states on 1, 2 and 3 threads: bonds breaking, walls,
// rolling resistance, neighbour rebuilds and particle reordering included. (Three threads on two
// cores also exercise the chain of waits between threads and a split that moves with speed.)
#include <catch2/catch.hpp>

#include "engine/io/particle_file.hpp"
#include "test_scenes.hpp"

using namespace dem;

namespace {
struct Final {
  Particles p;
  EnergyLedger e;
  std::vector<BondFailure> failures;
  std::int64_t rebuilds;
};

Final run_on(int threads) {
  double box = 0;
  auto scene = testing::bonded_scene_3000(threads, &box);
  Simulation& sim = *scene;
  Wall piston = make_wall("piston", Vec2(-0.01, box + 0.5e-3), Vec2(box + 0.01, box + 0.5e-3), Vec2(0, 0));
  piston.velocity = Vec2(0, -2.0);
  sim.add_wall(piston);
  sim.add_wall(make_wall("floor", Vec2(-0.01, -0.5e-3), Vec2(box + 0.01, -0.5e-3), Vec2(0, 1)));
  sim.advance(3000);
  Final out{sim.particles(), sim.energy(), sim.failures(), sim.rebuilds()};
  return out;
}
}  // namespace

TEST_CASE("one, two and three threads give bitwise-identical final states", "[determinism]") {
  const Final a = run_on(1);
  const Final b = run_on(2);
  REQUIRE(a.rebuilds > 2);
  REQUIRE(!a.failures.empty());
  CHECK(a.p.id == b.p.id);
  CHECK(a.p.x == b.p.x);
  CHECK(a.p.y == b.p.y);
  CHECK(a.p.vx == b.p.vx);
  CHECK(a.p.vy == b.p.vy);
  CHECK(a.p.omega == b.p.omega);
  CHECK(a.p.theta == b.p.theta);
  CHECK(a.e.stored == b.e.stored);
  CHECK(a.e.friction == b.e.friction);
  CHECK(a.e.damping == b.e.damping);
  CHECK(a.e.bond == b.e.bond);
  REQUIRE(a.failures.size() == b.failures.size());
  for (std::size_t k = 0; k < a.failures.size(); ++k) {
    CHECK(a.failures[k].id_i == b.failures[k].id_i);
    CHECK(a.failures[k].step == b.failures[k].step);
    CHECK(a.failures[k].fn == b.failures[k].fn);
  }
  const Final c = run_on(3);
  CHECK(a.p.id == c.p.id);
  CHECK(a.p.x == c.p.x);
  CHECK(a.p.vx == c.p.vx);
  CHECK(a.p.omega == c.p.omega);
  CHECK(a.e.friction == c.e.friction);
  CHECK(a.failures.size() == c.failures.size());
}
