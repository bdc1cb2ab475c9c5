// The adaptive loading control on scripted signals (engine/lab/loading_control.hpp): the speed
// falls at once when bonds break or near failure, rises at most 2x per point in calm
// stretches, and stays between loading_speed and speed_factor x loading_speed.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/errors.hpp"
#include "engine/lab/loading_control.hpp"

using namespace dem::lab;

namespace {
LabSettings adaptive(double factor = 8.0) {
  LabSettings s;
  s.loading = Loading::adaptive;
  s.loading_speed = 0.05;
  s.speed_factor = factor;
  s.slow_utilisation = 0.9;
  s.fast_utilisation = 0.6;
  s.calm_records = 3;
  return s;
}
}  // namespace

TEST_CASE("fixed loading never changes the speed", "[loading]") {
  LabSettings s;
  s.loading_speed = 0.02;
  LoadingController c(s, 0);
  CHECK_FALSE(c.adaptive());
  for (double u : {0.0, 0.5, 1.2}) CHECK(c.update(u, 0) == 0.02);
  CHECK(c.update(0.1, 10) == 0.02);
}

TEST_CASE("adaptive loading starts at the reference and speeds up only after calm_records calm points", "[loading]") {
  LoadingController c(adaptive(), 0);
  CHECK(c.speed() == 0.05);
  CHECK(c.update(0.1, 0) == 0.05);  // 1 calm point
  CHECK(c.update(0.1, 0) == 0.05);  // 2
  CHECK(c.update(0.1, 0) == Approx(0.10));  // 3: allowed, but at most doubling per point
  CHECK(c.update(0.1, 0) == Approx(0.20));
  CHECK(c.update(0.1, 0) == Approx(0.40));
  CHECK(c.update(0.1, 0) == Approx(0.40));  // the cap: 8 x 0.05
  CHECK(c.update(0.1, 0) == Approx(0.40));
}

TEST_CASE("a failure drops the speed to the reference at once and restarts the calm count", "[loading]") {
  // 7 failures before the loading started: they are not new.
  LoadingController c(adaptive(), 7);
  for (int k = 0; k < 10; ++k) c.update(0.2, 7);
  REQUIRE(c.speed() == Approx(0.40));
  CHECK(c.update(0.2, 8) == 0.05);
  CHECK(c.update(0.2, 8) == 0.05);
  CHECK(c.update(0.2, 8) == 0.05);
  CHECK(c.update(0.2, 8) == Approx(0.10));
}

TEST_CASE("the speed falls geometrically between fast_utilisation and slow_utilisation", "[loading]") {
  for (double u : {0.6, 0.65, 0.75, 0.85, 0.9, 0.95}) {
    LoadingController c(adaptive(16.0), 0);
    for (int k = 0; k < 20; ++k) c.update(0.0, 0);
    REQUIRE(c.speed() == Approx(0.8));
    // 16^t with t = (0.9 - u)/0.3 clipped to [0, 1]; a drop takes effect at once.
    const double t = std::clamp((0.9 - u) / 0.3, 0.0, 1.0);
    INFO("utilisation " << u);
    CHECK(c.update(u, 0) == Approx(0.05 * std::pow(16.0, t)));
  }
}

TEST_CASE("the speed never leaves [loading_speed, speed_factor x loading_speed] on a long scripted signal", "[loading]") {
  LoadingController c(adaptive(8.0), 0);
  std::int64_t total = 0;
  for (int k = 0; k < 2000; ++k) {
    const double u = 0.5 + 0.5 * std::sin(0.07 * k);
    const std::int64_t failures = (k % 97 == 0) ? 2 : 0;
    total += failures;
    const double v = c.update(u, total);
    REQUIRE(v >= 0.05);
    REQUIRE(v <= 0.40 * (1 + 1e-12));
    if (failures > 0 || u >= 0.9) REQUIRE(v == 0.05);
  }
}

TEST_CASE("fast_utilisation must lie below slow_utilisation", "[loading]") {
  LabSettings s = adaptive();
  s.fast_utilisation = 0.95;
  try {
    validate(s, "lab");
    FAIL("accepted");
  } catch (const dem::InputError& e) {
    CHECK(std::string(e.what()).find("fast_utilisation") != std::string::npos);
    CHECK(std::string(e.what()).find("slow_utilisation") != std::string::npos);
  }
}

TEST_CASE("adaptive_to_peak speeds up like adaptive before the peak and holds the reference after it", "[loading]") {
  LabSettings s = adaptive();
  s.loading = Loading::adaptive_to_peak;
  LoadingController c(s, 0);
  LoadingController plain(adaptive(), 0);
  CHECK(c.adaptive());
  // Before the peak: the same speeds as adaptive on the same signal.
  for (int k = 0; k < 6; ++k) CHECK(c.update(0.1, 0) == plain.update(0.1, 0));
  CHECK(c.speed() == Approx(0.4));  // 8 x 0.05 reached
  // The stress drops past the peak: at once the reference, and it stays there in a calm,
  // lightly loaded residual stage where adaptive speeds up again.
  CHECK(c.update(0.1, 0, true) == 0.05);
  CHECK(plain.update(0.1, 0, true) == Approx(0.4));
  for (int k = 0; k < 10; ++k) {
    CHECK(c.update(0.1, 0, false) == 0.05);  // the hold is for good, whatever the later signal
    plain.update(0.1, 0, false);
  }
  CHECK(plain.speed() == Approx(0.4));
  // The hold survives a checkpoint.
  LoadingController resumed(s, 0);
  resumed.restore(c.state());
  CHECK(resumed.update(0.0, 0) == 0.05);
}

namespace {
LabSettings elastic_fast(double share = 0.9) {
  LabSettings s = adaptive();
  s.loading = Loading::elastic_fast;
  s.elastic_share = share;
  return s;
}
struct Point {
  double x, y;
};
}  // namespace

TEST_CASE("tangent_over is the secant slope over the last window intervals, NaN before", "[loading]") {
  std::vector<Point> curve = {{0.0, 0.0}, {1.0, 2.0}, {2.0, 5.0}};
  auto x = [](const Point& p) { return p.x; };
  auto y = [](const Point& p) { return p.y; };
  CHECK(tangent_over(curve, 2, x, y) == Approx(2.5));  // (5 - 0) / (2 - 0)
  CHECK(tangent_over(curve, 1, x, y) == Approx(3.0));
  CHECK(std::isnan(tangent_over(curve, 3, x, y)));      // 3 points, 2 intervals
  curve.push_back({2.0, 7.0});
  CHECK(std::isnan(tangent_over(curve, 1, x, y)));      // no advance in x
}

TEST_CASE("elastic_fast ignores failures and utilisation while the stiffness holds", "[loading]") {
  LoadingController c(elastic_fast(), 0);
  CHECK(c.adaptive());
  CHECK(c.by_stiffness());
  CHECK(c.speed() == 0.05);
  // Bonds breaking (failures rising) and a bond at its strength do not slow it: only the
  // stiffness does. At most doubling per point, up to 8 x 0.05.
  const double expected[] = {0.10, 0.20, 0.40, 0.40, 0.40};
  for (int k = 0; k < 5; ++k) CHECK(c.update(1.0, 10 * k, false, 100.0) == Approx(expected[k]));
}

TEST_CASE("elastic_fast holds the reference for good from the first tangent below elastic_share of the stiffest", "[loading]") {
  LoadingController c(elastic_fast(0.9), 0);
  c.update(0, 0, false, 95.0);
  c.update(0, 0, false, 100.0);  // the stiffest so far
  CHECK(c.update(0, 0, false, 90.5) == Approx(0.40));  // 0.905 of it: still elastic
  CHECK(c.update(0, 0, false, 89.5) == 0.05);          // 0.895: damage has begun
  // Stiff again later (a transient): the hold stays, also across a checkpoint.
  CHECK(c.update(0, 0, false, 120.0) == 0.05);
  LoadingController resumed(elastic_fast(0.9), 0);
  resumed.restore(c.state());
  CHECK(resumed.update(0, 0, false, 200.0) == 0.05);
  // Before it: a resumed controller remembers the stiffest tangent.
  LoadingController early(elastic_fast(0.9), 0);
  early.update(0, 0, false, 100.0);
  LoadingController early_resumed(elastic_fast(0.9), 0);
  early_resumed.restore(early.state());
  CHECK(early_resumed.update(0, 0, false, 85.0) == 0.05);
}

TEST_CASE("elastic_fast waits for a tangent and stops speeding up past the peak", "[loading]") {
  LoadingController c(elastic_fast(), 0);
  // No tangent yet (NaN): it speeds up, nothing is held.
  CHECK(c.update(0, 0) == Approx(0.10));
  CHECK(c.update(0, 0, false, 50.0) == Approx(0.20));
  CHECK(c.update(0, 0, true, 50.0) == 0.05);  // dropped past the peak
  CHECK(c.update(0, 0, false, 50.0) == 0.05);
}

TEST_CASE("the other controls do not read the tangent", "[loading]") {
  LoadingController a(adaptive(), 0), b(adaptive(), 0);
  CHECK_FALSE(a.by_stiffness());
  for (int k = 0; k < 8; ++k) CHECK(a.update(0.1, 0, false, 1.0 / (k + 1)) == b.update(0.1, 0));
}

namespace {
LabSettings residual_fast() {
  LabSettings s;
  s.loading = Loading::residual_fast;
  s.loading_speed = 0.01;
  s.speed_factor = 4.0;
  s.elastic_share = 0.9;  // stable: |tangent| within 10 % of the stiffest tangent of the rise
  return s;
}
}  // namespace

TEST_CASE("residual_fast is the fixed control through the rise and the drop after the peak", "[loading]") {
  LoadingController c(residual_fast(), 0);
  CHECK(c.by_stiffness());
  // The rise, stiffest 100; failures and a flat tangent before the peak change nothing.
  for (double t : {80.0, 100.0, 60.0, 2.0, -1.0}) CHECK(c.update(0.0, 50, false, t) == 0.01);
  // The drop after the peak: steep, so still the reference speed.
  for (double t : {-300.0, -50.0, -11.0}) CHECK(c.update(0.0, 80, true, t) == 0.01);
}

TEST_CASE("residual_fast speeds up 2x per point in a stable residual stage and drops back at once", "[loading]") {
  LoadingController c(residual_fast(), 0);
  c.update(0.0, 0, false, 100.0);                  // stiffest tangent of the rise: 100
  CHECK(c.update(0.0, 10, true, 9.9) == 0.02);     // |9.9| <= 10: stable, 2x
  CHECK(c.update(0.0, 12, true, -9.9) == 0.04);    // either sign, failures ignored
  CHECK(c.update(0.0, 12, true, 0.0) == 0.04);     // never above speed_factor x loading_speed
  CHECK(c.update(0.0, 12, true, -10.5) == 0.01);   // the stress moves again: the reference at once
  CHECK(c.update(0.0, 12, true, 1.0) == 0.02);
  CHECK(c.update(0.0, 12, false, 1.0) == 0.01);    // back up to the peak: the reference
  CHECK(c.update(0.0, 12, true, NAN) == 0.01);     // no tangent: the reference
  // The tangent after the peak does not raise the scale: a stiff reloading counts as unstable.
  LoadingController d(residual_fast(), 0);
  d.update(0.0, 0, false, 100.0);
  CHECK(d.update(0.0, 0, true, 500.0) == 0.01);
  CHECK(d.update(0.0, 0, true, 5.0) == 0.02);      // still judged against 100
}
