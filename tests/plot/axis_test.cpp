// Axis ranges, ticks, pixel mapping and tick labels, without drawing anything.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "plot/axis.hpp"
#include "plot/clip.hpp"

using namespace dem::plot;
using Catch::Matchers::Contains;

namespace {
std::vector<double> approx_ticks(const AxisRange& r) { return nice_ticks(r); }

void check_ticks(const std::vector<double>& got, const std::vector<double>& want) {
  REQUIRE(got.size() == want.size());
  for (std::size_t i = 0; i < want.size(); ++i) CHECK(got[i] == Approx(want[i]).margin(1e-12));
}
}  // namespace

TEST_CASE("a linear axis over [0, 1] has ticks every 0.2", "[axis]") {
  check_ticks(approx_ticks({0, 1, false}), {0, 0.2, 0.4, 0.6, 0.8, 1.0});
}

TEST_CASE("linear ticks are 4 to 10 evenly spaced 1-2-5 steps inside the range", "[axis]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> mag(-8, 8), frac(-1, 1), span(0.05, 5);
  for (int trial = 0; trial < 500; ++trial) {
    const double scale = std::pow(10.0, mag(rng));
    const double lo = frac(rng) * scale * 3, hi = lo + span(rng) * scale;
    const auto t = nice_ticks({lo, hi, false});
    REQUIRE(t.size() >= 4);
    REQUIRE(t.size() <= 10);
    const double step = t[1] - t[0];
    const double mant = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    CHECK((std::abs(mant - 1) < 1e-6 || std::abs(mant - 2) < 1e-6 || std::abs(mant - 5) < 1e-6));
    for (std::size_t i = 0; i < t.size(); ++i) {
      CHECK(t[i] >= lo);
      CHECK(t[i] <= hi);
      if (i > 0) CHECK(t[i] - t[i - 1] == Approx(step).epsilon(1e-6));
      CHECK(std::abs(std::remainder(t[i], step)) < 1e-6 * step);  // on multiples of the step
    }
  }
}

TEST_CASE("a log axis puts its ticks on decades", "[axis]") {
  check_ticks(nice_ticks({1, 1e4, true}), {1, 10, 100, 1000, 1e4});
}

TEST_CASE("a log axis spanning few decades adds ticks at 2 and 5", "[axis]") {
  check_ticks(nice_ticks({1, 100, true}), {1, 2, 5, 10, 20, 50, 100});
}

TEST_CASE("a log axis over many decades thins its decade ticks to at most ten", "[axis]") {
  const auto t = nice_ticks({1e-10, 1e10, true});
  REQUIRE(t.size() >= 4);
  CHECK(t.size() <= 10);
  for (double v : t) {
    const double e = std::log10(v);
    CHECK(e == Approx(std::round(e)).margin(1e-9));
  }
}

TEST_CASE("a log axis narrower than a 1-2-5 gap still gets linear ticks", "[axis]") {
  const auto t = nice_ticks({2.1, 4.9, true});
  REQUIRE(t.size() >= 2);
  for (double v : t) {
    CHECK(v >= 2.1);
    CHECK(v <= 4.9);
  }
}

TEST_CASE("to_pixel maps the range ends to the pixel ends, also flipped", "[axis]") {
  const AxisRange r{-2, 6, false};
  CHECK(to_pixel(-2, r, 50, 850) == Approx(50));
  CHECK(to_pixel(6, r, 50, 850) == Approx(850));
  CHECK(to_pixel(2, r, 50, 850) == Approx(450));
  CHECK(to_pixel(-2, r, 500, 20) == Approx(500));  // y axis: value up, pixel down
  CHECK(to_pixel(6, r, 500, 20) == Approx(20));
}

TEST_CASE("a log axis maps the geometric mean of its ends to the middle pixel", "[axis]") {
  const AxisRange r{3, 3e5, true};
  CHECK(to_pixel(3, r, 100, 700) == Approx(100));
  CHECK(to_pixel(3e5, r, 100, 700) == Approx(700));
  CHECK(to_pixel(std::sqrt(3 * 3e5), r, 100, 700) == Approx(400));
  CHECK(std::isnan(to_pixel(0, r, 100, 700)));
  CHECK(std::isnan(to_pixel(-1, r, 100, 700)));
  CHECK(std::isnan(to_pixel(INFINITY, AxisRange{0, 1, false}, 0, 1)));
}

TEST_CASE("auto_range covers the data with a margin on nice bounds", "[axis]") {
  const AxisRange r = auto_range({0.23, 0.91, 0.5}, false, {}, {});
  CHECK(r.lo < 0.23);
  CHECK(r.hi > 0.91);
  CHECK(r.hi - r.lo < 1.5 * (0.91 - 0.23));
  // Data span 0.68 → tick step 0.1: bounds on fifths of it.
  CHECK(std::abs(std::remainder(r.lo, 0.02)) < 1e-9);
  CHECK(std::abs(std::remainder(r.hi, 0.02)) < 1e-9);
  // 0..2 padded to 2.08 → 2.1 (not a whole extra tick step).
  CHECK(auto_range({0, 2}, false, {}, {}).hi == Approx(2.1));
}

TEST_CASE("auto_range does not pad data that start at zero below zero", "[axis]") {
  CHECK(auto_range({0, 3, 37.3}, false, {}, {}).lo == 0.0);
  CHECK(auto_range({-5, -1, 0}, false, {}, {}).hi == 0.0);
}

TEST_CASE("auto_range uses given bounds exactly and ignores non-finite values", "[axis]") {
  const AxisRange r = auto_range({5, NAN, INFINITY}, false, 0.0, 1.0);
  CHECK(r.lo == 0.0);
  CHECK(r.hi == 1.0);
  const AxisRange half_fixed = auto_range({2, 9, NAN}, false, 0.0, {});
  CHECK(half_fixed.lo == 0.0);
  CHECK(half_fixed.hi >= 9);
  CHECK(half_fixed.hi < 11);
}

TEST_CASE("auto_range on a log axis ignores values at or below zero", "[axis]") {
  const AxisRange r = auto_range({-3, 0, 2, 700}, true, {}, {});
  CHECK(r.log);
  CHECK(r.lo > 0);
  CHECK(r.lo <= 2);
  CHECK(r.lo >= 0.5);
  CHECK(r.hi >= 700);
  CHECK(r.hi <= 2000);
}

TEST_CASE("auto_range gives a default window without data and widens a constant", "[axis]") {
  const AxisRange none = auto_range({}, false, {}, {});
  CHECK(none.lo == 0.0);
  CHECK(none.hi == 1.0);
  const AxisRange log_none = auto_range({-1}, true, {}, {});
  CHECK(log_none.lo == 1.0);
  CHECK(log_none.hi == 10.0);
  const AxisRange flat = auto_range({4, 4, 4}, false, {}, {});
  CHECK(flat.lo < 4);
  CHECK(flat.hi > 4);
}

TEST_CASE("auto_range rejects crossed bounds and non-positive log bounds", "[axis]") {
  CHECK_THROWS_WITH(auto_range({1}, false, 2.0, 1.0), Contains("minimum"));
  CHECK_THROWS_AS(auto_range({1}, false, 1.0, 1.0), std::runtime_error);
  CHECK_THROWS_WITH(auto_range({1}, true, 0.0, {}), Contains("log"));
}

TEST_CASE("tick labels are compact", "[axis]") {
  CHECK(tick_label(0.2, 0.2) == "0.2");
  CHECK(tick_label(0.6000000000000001, 0.2) == "0.6");
  CHECK(tick_label(1.0, 0.2) == "1.0");
  CHECK(tick_label(15, 5) == "15");
  CHECK(tick_label(-0.05, 0.05) == "-0.05");
  CHECK(tick_label(2.7755575615628914e-17, 0.1) == "0");
  CHECK(tick_label(2.5e6, 5e5) == "2.5e+06");
  CHECK(tick_label(3e6, 5e5) == "3e+06");
  CHECK(tick_label(1e-5) == "1e-05");
  CHECK(tick_label(1000) == "1000");
  CHECK(tick_label(0.02) == "0.02");
}

TEST_CASE("labels of one axis share one notation", "[axis]") {
  // Ticks 0, 5e-4, 1e-3, 1.5e-3: all scientific rather than a mix.
  CHECK(tick_label(5e-4, 5e-4) == "5e-04");
  CHECK(tick_label(1e-3, 5e-4) == "1e-03");
  CHECK(tick_label(1.5e-3, 5e-4) == "1.5e-03");
}

TEST_CASE("a clipped segment keeps its inside end and stops at the rectangle", "[clip]") {
  const Rect r{0, 0, 100, 50};
  double x0 = 10.3, y0 = 20.7, x1 = 210.3, y1 = 20.7;
  REQUIRE(clip_segment(x0, y0, x1, y1, r));
  CHECK(x0 == 10.3);
  CHECK(y0 == 20.7);
  CHECK(x1 == Approx(100));
  CHECK(y1 == Approx(20.7));

  double a0 = -1e12, b0 = -1e12, a1 = 1e12, b1 = 1e12;  // through the corner region
  REQUIRE(clip_segment(a0, b0, a1, b1, r));
  CHECK(a0 == Approx(0).margin(1e-3));
  CHECK(a1 == Approx(50).margin(1e-3));
}

TEST_CASE("a segment that misses the rectangle is rejected", "[clip]") {
  const Rect r{0, 0, 100, 50};
  double x0 = -10, y0 = 60, x1 = 200, y1 = 60;  // parallel, above
  CHECK_FALSE(clip_segment(x0, y0, x1, y1, r));
  double a0 = 150, b0 = -10, a1 = 250, b1 = 80;
  CHECK_FALSE(clip_segment(a0, b0, a1, b1, r));
}

TEST_CASE("log decades far from 1 are labelled as powers of ten", "[axis]") {
  const AxisRange r{1e-7, 1e-2, true};
  const auto labels = tick_labels(r, nice_ticks(r));
  REQUIRE(labels.size() == 6);
  CHECK(labels.front() == "10^-7");
  CHECK(labels.back() == "10^-2");
}

TEST_CASE("log decades near 1 keep plain labels", "[axis]") {
  const AxisRange r{0.01, 1e4, true};
  const auto labels = tick_labels(r, nice_ticks(r));
  CHECK(labels == std::vector<std::string>{"0.01", "0.1", "1", "10", "100", "1000", "10000"});
}

TEST_CASE("log 1-2-5 labels switch to scientific together", "[axis]") {
  const AxisRange r{5e-4, 2e-2, true};
  const auto labels = tick_labels(r, nice_ticks(r));
  REQUIRE(!labels.empty());
  for (const auto& l : labels) CHECK(l.find('e') != std::string::npos);
  CHECK(labels.front() == "5e-04");
}

TEST_CASE("linear tick labels follow the axis step", "[axis]") {
  const AxisRange r{0, 1, false};
  CHECK(tick_labels(r, nice_ticks(r)) == std::vector<std::string>{"0", "0.2", "0.4", "0.6", "0.8", "1.0"});
}
