// The direct shear test of jointed rock (paper section 3.2) on a small box: the servo holds the
// normal stress, the outcomes follow from the recorded curve and failure list as defined, the
// run stops at the residual stage, and a too-fast shear is flagged by its inertial number.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/schema_json.hpp"
#include "engine/lab/direct_shear.hpp"
#include "engine/lab/lab_registry.hpp"
#include "small_shear_box.hpp"

using namespace dem::lab;

using testing::small_shear_box;

TEST_CASE("direct shear: servo-held normal stress, outcomes from the curve, stop at the residual stage") {
  LabSettings lab;
  lab.loading_speed = 0.05;
  lab.dt_factor = 0.5;
  lab.max_strain = 0.2;  // 6 mm: room to reach the residual stage
  const DirectShearSpec spec = small_shear_box();
  const MicroParams micro;
  // Snapshots every 20 % of the strain limit besides the peak and the end (the hook only records).
  std::vector<SnapshotPoint> snapshots;
  RunContext context;
  context.snapshot_every = 0.2;
  context.snapshot = [&](const dem::Simulation&, const SnapshotPoint& at) {
    snapshots.push_back(at);
    return std::vector<std::string>{at.label + ".vtp"};
  };
  const DirectShearResult r = run_direct_shear(micro, spec, lab, 1, context);
  REQUIRE(r.curve.size() > 20);
  REQUIRE(r.joint_particles > 0);

  // Peak: the largest recorded shear stress, at its displacement; crack initiation: the stress
  // at the first failure, between the point before it and the first point that counted one.
  double peak = 0, at = 0;
  std::size_t first_crack = 0;
  for (std::size_t k = 0; k < r.curve.size(); ++k) {
    const ShearPoint& p = r.curve[k];
    if (p.shear_stress > peak) { peak = p.shear_stress; at = p.displacement; }
    if (first_crack == 0 && p.failures.total() > 0) first_crack = k;
  }
  CHECK(r.peak_stress == peak);
  CHECK(r.peak_displacement == at);
  REQUIRE(first_crack > 0);
  const double lo = std::min(r.curve[first_crack - 1].shear_stress, r.curve[first_crack].shear_stress);
  const double hi = std::max(r.curve[first_crack - 1].shear_stress, r.curve[first_crack].shear_stress);
  CHECK(r.crack_init_stress >= lo);
  CHECK(r.crack_init_stress <= hi);
  CHECK(r.crack_init_stress <= r.peak_stress);
  // The run ended past the peak, on a residual below it (the rock bridges were cut).
  CHECK(r.curve.back().displacement > r.peak_displacement + 2 * spec.residual_window);
  CHECK(r.residual_stress < r.peak_stress);
  CHECK(r.curve.back().displacement < lab.max_strain * spec.width);

  // Servo on the top wall: 0.1 MPa within 5% on average while shearing up to the peak.
  double sum = 0;
  int n = 0;
  for (const ShearPoint& p : r.curve)
    if (p.displacement <= r.peak_displacement) { sum += p.normal_stress; ++n; }
  REQUIRE(n > 0);
  CHECK(sum / n == Approx(spec.normal_stress).epsilon(0.05));

  // Failure bookkeeping: the types add up; the bridge measure counts the failures given to it.
  const FailureCounts& f = r.final_failures;
  CHECK(f.total() >= static_cast<std::int64_t>(r.failures.size()));
  CHECK(f.total() > 0);
  CHECK(r.bridges.failures_in_bridges <= static_cast<std::int64_t>(r.failures.size()));
  CHECK(r.bridges.compression_side_in_band <= r.bridges.compression_side);

  // Quasi-static check: I = (v / H) d_mean sqrt(rho / peak), computed here independently; at
  // 0.05 m/s on an 18 mm box (2.8 /s) it is above 1e-4 and the run says so.
  const double expected =
      lab.loading_speed / spec.height * spec.packing.sizes.d_mean * std::sqrt(micro.density / r.peak_stress);
  CHECK(r.inertial_number == Approx(expected).epsilon(1e-12));
  CHECK(expected > 1e-4);
  REQUIRE(r.warnings.size() == 1);
  CHECK(r.warnings[0].find("inertial number") != std::string::npos);

  // The periodic snapshots: at_20pct, at_40pct, ... as far as the run went, each at the first
  // record past its share of the strain limit, in order; the peak one once, the end one last.
  const double limit = lab.max_strain * spec.width;
  std::vector<std::string> periodic;
  for (const SnapshotPoint& s : snapshots)
    if (s.periodic) {
      periodic.push_back(s.label);
      const double share = 0.2 * static_cast<double>(periodic.size());
      CHECK(s.x >= share * limit);
      CHECK(s.x < share * limit + 2 * (r.curve[1].displacement - r.curve[0].displacement) + 1e-9);
    }
  const auto reached = static_cast<std::size_t>(std::floor(r.curve.back().displacement / (0.2 * limit)));
  REQUIRE(reached >= 1);
  CHECK(periodic.size() == reached);
  CHECK(periodic.front() == "at_20pct");
  CHECK(std::count_if(snapshots.begin(), snapshots.end(), [](const SnapshotPoint& s) { return s.label == "peak"; }) == 1);
  CHECK(snapshots.back().label == "end");
  CHECK(snapshots.back().x == r.curve.back().displacement);
  for (std::size_t k = 1; k < snapshots.size(); ++k) CHECK(snapshots[k].x >= snapshots[k - 1].x);
  CHECK(r.artifacts.size() == snapshots.size());
}

TEST_CASE("direct shear settings out of range are refused naming the field") {
  DirectShearSpec s = small_shear_box();
  s.shear_sense = 0;
  CHECK_THROWS_WITH(validate(s), Catch::Matchers::Contains("shear_sense") && Catch::Matchers::Contains("-1"));
  s = small_shear_box();
  s.joint_length = 0.05;  // longer than the box is wide
  CHECK_THROWS_WITH(validate(s), Catch::Matchers::Contains("joint_length"));
}

TEST_CASE("direct shear with residual_at: the run goes to that displacement and the residual is the window before it") {
  LabSettings lab;
  lab.loading_speed = 0.05;
  lab.dt_factor = 0.5;
  lab.max_strain = 0.2;  // 6 mm
  DirectShearSpec spec = small_shear_box();
  spec.residual_at = 0.004;  // past the first stable stretch of the plain run above
  const DirectShearResult r = run_direct_shear(MicroParams{}, spec, lab, 1);
  REQUIRE(r.curve.size() > 20);
  // It stops at the first record at or past residual_at, not at a stable stretch before.
  CHECK(r.curve.back().displacement >= spec.residual_at);
  CHECK(r.curve[r.curve.size() - 2].displacement < spec.residual_at);
  // The residual: the plain mean of the recorded stresses in (residual_at - window, residual_at].
  double sum = 0;
  int n = 0;
  for (const ShearPoint& p : r.curve)
    if (p.displacement > spec.residual_at - spec.residual_window && p.displacement <= spec.residual_at) {
      sum += p.shear_stress;
      ++n;
    }
  REQUIRE(n >= 3);
  CHECK(r.residual_stress == Approx(sum / n).epsilon(1e-12));
  CHECK(r.peak_displacement < spec.residual_at - spec.residual_window);
  CHECK(r.residual_stress < r.peak_stress);
}

TEST_CASE("residual_at is written only when set, so runs stored before it keep their keys") {
  DirectShearSpec s = small_shear_box();
  CHECK_FALSE(dem::schema::to_json(direct_shear_schema(), s).contains("residual_at"));
  s.residual_at = 0.004;
  const nlohmann::json j = dem::schema::to_json(direct_shear_schema(), s);
  REQUIRE(j.contains("residual_at"));
  DirectShearSpec back = small_shear_box();
  dem::schema::read_json(direct_shear_schema(), back, j, "spec");
  CHECK(back.residual_at == 0.004);
  // The lab test refuses a place before one window or past the strain limit, naming the field.
  const auto& test = lab_test("direct_shear", "test");
  nlohmann::json spec = test.complete_spec({{"width", 0.03}, {"height", 0.018}, {"joint_count", 2},
                                            {"joint_length", 0.006}, {"residual_window", 0.0006}}, "test");
  LabSettings lab;
  lab.max_strain = 0.2;
  spec["residual_at"] = 0.0003;
  CHECK_THROWS_WITH(test.check(MicroParams{}, spec, lab, "spec"),
                    Catch::Matchers::Contains("residual_at = 0.0003") && Catch::Matchers::Contains("residual_window"));
  spec["residual_at"] = 0.007;
  CHECK_THROWS_WITH(test.check(MicroParams{}, spec, lab, "spec"), Catch::Matchers::Contains("max_strain * width"));
  spec["residual_at"] = 0.004;
  CHECK_NOTHROW(test.check(MicroParams{}, spec, lab, "spec"));
}
