// A run result sent between ranks comes back bit for bit; a damaged buffer never decodes.
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include <catch2/catch.hpp>

#include "cluster/protocol.hpp"
#include "store/run_result_codec.hpp"

using namespace dem;

namespace {

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

store::RunResult awkward_result() {
  store::RunResult r;
  r.outcomes = {{"ucs", 2.153e6},
                {"nan", std::numeric_limits<double>::quiet_NaN()},
                {"inf", -std::numeric_limits<double>::infinity()},
                {"negative_zero", -0.0},
                {"subnormal", std::numeric_limits<double>::denorm_min()},
                {"third", 1.0 / 3.0}};
  r.series = {{"stress", {0.0, 1e-9, 0.1 + 0.2}, {1.0, 2.0, std::nextafter(3.0, 4.0)}}, {"empty", {}, {}}};
  store::EventRow e;
  e.step = 123456789012;
  e.time = 0.25;
  e.displacement = 1e-5;
  e.x = -0.01;
  e.y = 0.02;
  e.particle_i = 17;
  e.particle_j = -1;
  e.type = "TST";
  e.f = 1.5;
  e.fn = -2.5;
  e.fs = 3.5;
  e.m = 4.5e-7;
  r.events = {e, store::EventRow{}};
  r.artifacts = {{"peak_particles", "vtk", "fields/c/key/peak_particles.vtp"}, {"", "", ""}};
  r.wall_s = 12.75;
  r.particles = 29742;
  r.steps = 185000;
  r.threads = 3;
  return r;
}

}  // namespace

TEST_CASE("an encoded run result decodes to the same bits, NaN, infinities and -0 included", "[cluster][codec]") {
  const store::RunResult in = awkward_result();
  const store::RunResult out = store::decode_run_result(store::encode_run_result(in));
  REQUIRE(out.outcomes.size() == in.outcomes.size());
  for (const auto& [name, v] : in.outcomes) CHECK(bits(out.outcomes.at(name)) == bits(v));
  REQUIRE(out.series.size() == 2);
  for (std::size_t s = 0; s < in.series.size(); ++s) {
    CHECK(out.series[s].name == in.series[s].name);
    REQUIRE(out.series[s].x.size() == in.series[s].x.size());
    for (std::size_t k = 0; k < in.series[s].x.size(); ++k) {
      CHECK(bits(out.series[s].x[k]) == bits(in.series[s].x[k]));
      CHECK(bits(out.series[s].y[k]) == bits(in.series[s].y[k]));
    }
  }
  REQUIRE(out.events.size() == 2);
  const auto& e = out.events[0];
  CHECK(e.step == 123456789012);
  CHECK(e.particle_i == 17);
  CHECK(e.particle_j == -1);
  CHECK(e.type == "TST");
  CHECK(bits(e.m) == bits(4.5e-7));
  CHECK(bits(e.fn) == bits(-2.5));
  CHECK(out.artifacts[0].path == "fields/c/key/peak_particles.vtp");
  CHECK(out.artifacts[1].label.empty());
  CHECK(out.wall_s == 12.75);
  CHECK(out.particles == 29742);
  CHECK(out.steps == 185000);
  CHECK(out.threads == 3);
}

TEST_CASE("a cut, padded or foreign buffer is refused, never decoded in part", "[cluster][codec]") {
  const std::string bytes = store::encode_run_result(awkward_result());
  for (std::size_t cut : {std::size_t{0}, std::size_t{3}, std::size_t{40}, bytes.size() / 2, bytes.size() - 1})
    CHECK_THROWS_WITH(store::decode_run_result(std::string_view(bytes).substr(0, cut)),
                      Catch::Matchers::Contains("run result"));
  CHECK_THROWS_WITH(store::decode_run_result(bytes + "x"), Catch::Matchers::Contains("left over"));
  std::string foreign = bytes;
  foreign[0] = 'X';
  CHECK_THROWS_WITH(store::decode_run_result(foreign), Catch::Matchers::Contains("wrong header"));
  // A count that claims more items than the buffer can hold is caught before any allocation.
  std::string huge = store::encode_run_result(store::RunResult{});
  huge[36] = '\x7f';  // the outcome count's top byte (after magic 4 + wall_s 8 + 3 x 8)
  huge[39] = '\x7f';
  CHECK_THROWS(store::decode_run_result(huge));
}

TEST_CASE("progress points and sent files keep their values and names", "[cluster][codec]") {
  const cluster::Progress p = cluster::decode_progress(cluster::encode_progress({1e-4, -2.5e5, 42}));
  CHECK(p.x == 1e-4);
  CHECK(p.stress == -2.5e5);
  CHECK(p.failures == 42);
  CHECK_THROWS(cluster::decode_progress("short"));
  const std::string binary("a\0b\xff", 4);
  const auto [name, content] = cluster::decode_file(cluster::encode_file("fields/c/k/peak.png", binary));
  CHECK(name == "fields/c/k/peak.png");
  CHECK(content == binary);
  CHECK_THROWS(cluster::decode_file(std::string(8, '\x7f')));
}
