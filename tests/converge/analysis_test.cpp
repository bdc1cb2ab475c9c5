// Convergence analysis on synthetic runs: seed means and scatter, errors against the
// reference, the Pareto front, and the choice of the cheapest setting within a tolerance.
#include <catch2/catch.hpp>

#include <cmath>

#include "converge/convergence.hpp"
#include "common/errors.hpp"
#include "engine/lab/lab_registry.hpp"

using namespace dem::converge;

namespace {

RunRecord run(Knob k, double value, std::uint64_t seed, std::map<std::string, double> outcomes, double particle_steps,
              double wall_s = 1.0, const std::string& loading = "fixed") {
  RunRecord r;
  r.campaign_id = 7;
  r.knob = k;
  r.value = value;
  r.loading = loading;
  r.seed = seed;
  r.outcomes = std::move(outcomes);
  r.particle_steps = particle_steps;
  r.wall_s = wall_s;
  return r;
}

// Brazilian loading-rate study: tensile means 1.01, 1.06, 1.32 MPa at 0.025, 0.1, 0.4 m/s;
// cost proportional to 1/speed.
std::vector<RunRecord> rate_runs() {
  std::vector<RunRecord> rs;
  const std::vector<std::pair<double, std::pair<double, double>>> data = {
      {0.4, {1.30e6, 1.34e6}}, {0.1, {1.05e6, 1.07e6}}, {0.025, {1.00e6, 1.02e6}}};
  for (const auto& [v, t] : data) {
    rs.push_back(run(Knob::loading_speed, v, 1, {{"tensile", t.first}}, 1e6 / v, 0.1 / v));
    rs.push_back(run(Knob::loading_speed, v, 2, {{"tensile", t.second}}, 1e6 / v, 0.1 / v));
  }
  return rs;
}

// Synthetic knob with the given (value, error-producing mean, particle-steps); one seed each.
KnobSummary knob_of(Knob k, const std::vector<std::tuple<double, double, double>>& pts, std::optional<double> ref = {}) {
  std::vector<RunRecord> rs;
  for (const auto& [v, mean, cost] : pts) rs.push_back(run(k, v, 1, {{"tensile", mean}}, cost, cost / 1e6));
  return summarize("brazilian", k, rs, ref);
}

}  // namespace

TEST_CASE("seed mean, sample scatter and relative error against the slowest rate") {
  const KnobSummary s = summarize("brazilian", Knob::loading_speed, rate_runs(), 0.025);
  REQUIRE(s.settings.size() == 3);
  CHECK(s.reference_value == 0.025);
  CHECK(s.settings[0].value == 0.025);  // ascending
  CHECK(s.settings[0].reference);
  CHECK(s.settings[0].error == 0.0);
  const Setting& mid = s.settings[1];
  CHECK(mid.value == 0.1);
  CHECK(mid.seeds == 2);
  CHECK(mid.mean.at("tensile") == Approx(1.06e6));
  CHECK(mid.scatter.at("tensile") == Approx(std::sqrt(2.0) * 0.01e6));  // sd of {1.05, 1.07}
  CHECK(mid.error == Approx(0.05 / 1.01));
  CHECK(mid.rel_scatter.at("tensile") == Approx(std::sqrt(2.0) * 0.01 / 1.01));
  // Paired by seed: both seeds are 0.05 MPa above their reference run, so the error has no scatter...
  CHECK(mid.error_scatter() == Approx(0.0).margin(1e-12));
  // ...while at 0.4 m/s they are 0.30 and 0.32 above: sd 0.01414 / 1.01.
  CHECK(s.settings[2].error == Approx(0.31 / 1.01));
  CHECK(s.settings[2].error_scatter() == Approx(std::sqrt(2.0) * 0.01 / 1.01));
  CHECK(mid.particle_steps == Approx(1e7));
  CHECK(mid.wall_s == Approx(1.0));
}

TEST_CASE("paired differences: the signed mean over shared seeds of x - x_ref, relative to the reference mean, "
          "with its standard error, in the summary, its JSON and its table") {
  // Reference (0.025 m/s) per seed 10, 12, 14 MPa (mean 12); at 0.1 m/s 11, 12.5, 15.5: the
  // differences 1, 0.5, 1.5 MPa have mean 1 and sd 0.5, so +8.33 % with SE 0.5 / 12 / sqrt(3).
  std::vector<RunRecord> rs;
  const std::vector<double> ref = {10e6, 12e6, 14e6}, fast = {11e6, 12.5e6, 15.5e6};
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    rs.push_back(run(Knob::loading_speed, 0.025, seed, {{"tensile", ref[seed - 1]}}, 4e6));
    rs.push_back(run(Knob::loading_speed, 0.1, seed, {{"tensile", fast[seed - 1]}}, 1e6));
  }
  // A fourth seed at the fast rate only: the reference has no value of it, so it is not paired.
  rs.push_back(run(Knob::loading_speed, 0.1, 4, {{"tensile", 30e6}}, 1e6));
  const KnobSummary s = summarize("brazilian", Knob::loading_speed, rs, 0.025);
  const PairedError& p = s.settings.at(1).paired.at("tensile");
  CHECK(p.seeds == 3);
  CHECK(p.difference == Approx(1e6));
  CHECK(p.mean == Approx(1.0 / 12));
  CHECK(p.scatter == Approx(0.5 / 12));
  CHECK(p.se() == Approx(0.5 / 12 / std::sqrt(3.0)));
  CHECK(s.settings.at(0).paired.at("tensile").mean == 0.0);  // the reference against itself
  const nlohmann::json j = to_json(s).at("settings").at(1).at("paired").at("tensile");
  CHECK(j.at("mean").get<double>() == Approx(1.0 / 12));
  CHECK(j.at("se").get<double>() == Approx(p.se()));
  CHECK(j.at("difference").get<double>() == Approx(1e6));
  const std::string table = format_summary(s);
  CAPTURE(table);
  CHECK_THAT(table, Catch::Contains("paired with the reference by seed") && Catch::Contains("+8.33%+-2.41%"));
}

TEST_CASE("a given reference replaces the default one; a reference without runs is refused") {
  const KnobSummary s = summarize("brazilian", Knob::loading_speed, rate_runs(), 0.1);
  CHECK(s.reference_value == 0.1);
  CHECK(s.settings[0].error == Approx(0.05 / 1.06));
  CHECK_THROWS_AS(summarize("brazilian", Knob::loading_speed, rate_runs(), 0.3), dem::InputError);
  CHECK_THROWS_WITH(summarize("brazilian", Knob::loading_speed, rate_runs(), 0.3), Catch::Contains("no runs"));
}

TEST_CASE("default references: smallest time step, lowest damping, finest resolution") {
  std::vector<RunRecord> dt = {run(Knob::dt_factor, 0.5, 1, {}, 1), run(Knob::dt_factor, 0.1, 1, {}, 1),
                               run(Knob::dt_factor, 0.2, 1, {}, 1)};
  CHECK(default_reference(Knob::dt_factor, dt) == 0.1);
  std::vector<RunRecord> damp = {run(Knob::local_damping, 0.9, 1, {}, 1), run(Knob::local_damping, 0.5, 1, {}, 1)};
  CHECK(default_reference(Knob::local_damping, damp) == 0.5);
  // Particles across: 40 is the finest (smallest d_mean outcome)...
  std::vector<RunRecord> res = {run(Knob::resolution, 10, 1, {{"d_mean", 2.5e-3}}, 1),
                                run(Knob::resolution, 40, 1, {{"d_mean", 0.625e-3}}, 1),
                                run(Knob::resolution, 20, 1, {{"d_mean", 1.25e-3}}, 1)};
  CHECK(default_reference(Knob::resolution, res) == 40);
  // ...and without d_mean outcomes, values < 1 are diameters (smallest finest).
  std::vector<RunRecord> dm = {run(Knob::resolution, 0.002, 1, {}, 1), run(Knob::resolution, 0.0007, 1, {}, 1)};
  CHECK(default_reference(Knob::resolution, dm) == 0.0007);
}

TEST_CASE("UCS error is the largest over E, nu, UCS and crack initiation, and names that outcome") {
  std::vector<RunRecord> rs = {
      run(Knob::dt_factor, 0.1, 1, {{"E", 4.0e8}, {"nu", 0.20}, {"ucs", 2.0e6}, {"crack_init_stress", 1.0e6}}, 10),
      run(Knob::dt_factor, 0.4, 1, {{"E", 4.1e8}, {"nu", 0.23}, {"ucs", 2.02e6}, {"crack_init_stress", 1.04e6}}, 2.5),
  };
  const KnobSummary s = summarize("ucs", Knob::dt_factor, rs);
  const Setting& st = s.settings[1];
  CHECK(st.rel_error.at("E") == Approx(0.025));
  CHECK(st.rel_error.at("ucs") == Approx(0.01));
  CHECK(st.rel_error.at("nu") == Approx(0.15));
  CHECK(st.rel_error.at("crack_init_stress") == Approx(0.04));
  CHECK(st.error == Approx(0.15));
  CHECK(st.worst == "nu");
  // The crack initiation counts: worse than nu, it is the error.
  std::vector<RunRecord> cracked = rs;
  cracked[1].outcomes["crack_init_stress"] = 1.2e6;
  CHECK(summarize("ucs", Knob::dt_factor, cracked).settings[1].worst == "crack_init_stress");
  // A run without an outcome of interest is refused, naming it.
  rs.push_back(run(Knob::dt_factor, 0.2, 1, {{"E", 4e8}, {"ucs", 2e6}, {"crack_init_stress", 1e6}}, 5));
  CHECK_THROWS_WITH(summarize("ucs", Knob::dt_factor, rs), Catch::Contains("'nu'"));
}

TEST_CASE("Pareto front: non-dominated points by ascending cost, ties kept") {
  const std::vector<CostError> pts = {{1, 0.5}, {2, 0.2}, {3, 0.3}, {4, 0.1}, {2, 0.2}, {0.5, 0.9}, {4, 0.15}};
  const std::vector<std::size_t> f = pareto_front(pts);
  REQUIRE(f.size() == 5);
  CHECK(f[0] == 5);  // cheapest, whatever its error
  CHECK(f[1] == 0);
  CHECK(f[2] == 1);  // the two equal points
  CHECK(f[3] == 4);
  CHECK(f[4] == 3);  // (3, 0.3) is beaten by (2, 0.2); (4, 0.15) by (4, 0.1)
  CHECK(pareto_front({}).empty());
}

TEST_CASE("choose: the cheapest loading rate inside the tolerance, not one beyond a failing slower rate") {
  // errors vs the reference 0.0125: 0.025 1%, 0.05 1.5%, 0.1 5%, 0.2 1% (a lucky fast one).
  const double ref = 1.0e6;
  const KnobSummary s = knob_of(Knob::loading_speed, {{0.0125, ref, 80e6},
                                                     {0.025, ref * 1.01, 40e6},
                                                     {0.05, ref * 0.985, 20e6},
                                                     {0.1, ref * 1.05, 10e6},
                                                     {0.2, ref * 1.01, 5e6}},
                                0.0125);
  const Choice c = choose(s, 0.02);
  CHECK(c.value == 0.05);
  CHECK(c.error == Approx(0.015));
  CHECK(c.cost_ratio == Approx(4.0));
  CHECK(c.time_ratio == Approx(4.0));
  CHECK_THAT(c.why, Catch::Contains("0.1 is outside"));
  CHECK_THAT(c.why, Catch::Contains("not 0.2"));
  CHECK(choose(s, 0.10).value == 0.2);      // everything inside: the fastest
  CHECK(choose(s, 0.001).value == 0.0125);  // nothing inside: the reference itself
  CHECK_THAT(choose(s, 0.001).why, Catch::Contains("reference itself"));
  CHECK_THROWS_AS(choose(s, 0.0), dem::InputError);
}

TEST_CASE("choose: damping is judged between the candidate and the reference, cheapest wins") {
  const double ref = 2.0e6;
  const KnobSummary s = knob_of(Knob::local_damping, {{0.5, ref, 10e6}, {0.7, ref * 1.01, 9.8e6}, {0.9, ref * 1.04, 9.5e6}});
  CHECK(s.reference_value == 0.5);
  CHECK(choose(s, 0.02).value == 0.7);
  CHECK(choose(s, 0.05).value == 0.9);
  // Against the middle value as reference both neighbours are inside 3%: 0.9 is cheaper.
  const KnobSummary m = knob_of(Knob::local_damping, {{0.5, ref, 10e6}, {0.7, ref * 1.01, 9.8e6}, {0.9, ref * 1.04, 9.5e6}}, 0.7);
  CHECK(choose(m, 0.03).value == 0.9);
}

TEST_CASE("choose: a choice inside the tolerance by its mean only says it is not resolved") {
  // Four seeds; the reference 0.0125 at 1.0 MPa for every seed; 0.05 is 1 % high on average.
  // Paired differences +1 % each: resolved. +1 % +- 3 % (sd 3.46 %, se 1.73 %): 1 % + 3.46 % > 2 %.
  const auto runs = [](const std::vector<double>& fast) {
    std::vector<RunRecord> rs;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      rs.push_back(run(Knob::loading_speed, 0.0125, seed, {{"tensile", 1.0e6}}, 80e6));
      rs.push_back(run(Knob::loading_speed, 0.05, seed, {{"tensile", 1.0e6 * (1 + fast[seed - 1])}}, 20e6));
    }
    return summarize("brazilian", Knob::loading_speed, rs, 0.0125);
  };
  const Choice steady = choose(runs({0.01, 0.01, 0.01, 0.01}), 0.02);
  CHECK(steady.value == 0.05);
  CHECK(steady.seeds == 4);
  CHECK(steady.error_se == Approx(0.0).margin(1e-12));
  CHECK(steady.resolved);
  CHECK_THAT(steady.why, !Catch::Contains("NOT RESOLVED"));

  const Choice noisy = choose(runs({0.04, -0.02, 0.04, -0.02}), 0.02);
  CHECK(noisy.value == 0.05);  // the rule is the mean, as before
  CHECK(noisy.error == Approx(0.01));
  CHECK(noisy.error_scatter == Approx(std::sqrt(0.0012)));  // sd of the paired differences
  CHECK(noisy.error_se == Approx(std::sqrt(0.0012) / 2));
  CHECK(!noisy.resolved);
  CHECK_THAT(noisy.why, Catch::Contains("NOT RESOLVED") && Catch::Contains("with 4 seeds"));
  // The reference itself needs no resolving.
  CHECK(choose(runs({0.04, -0.02, 0.04, -0.02}), 0.001).resolved);
}

TEST_CASE("chosen settings: per-knob choices, lab defaults for knobs without data, JSON fields") {
  const double ref = 1.0e6;
  std::vector<KnobSummary> ks;
  ks.push_back(knob_of(Knob::loading_speed, {{0.025, ref, 40e6}, {0.05, ref * 1.01, 20e6}, {0.1, ref * 1.03, 10e6}}, 0.025));
  ks.push_back(knob_of(Knob::dt_factor, {{0.1, ref, 40e6}, {0.2, ref * 1.002, 20e6}, {0.5, ref * 1.015, 8e6}}));
  const ChosenSettings c = choose_settings("brazilian", ks, 0.02, 0.025);
  CHECK(c.loading_speed == 0.05);
  CHECK(c.dt_factor == 0.5);
  // The time-step cap: 0.5 is inside but above a cap of 0.3, so 0.2 is taken.
  const ChosenSettings capped = choose_settings("brazilian", ks, 0.02, 0.025, 0.3);
  CHECK(capped.dt_factor == 0.2);
  CHECK_THAT(capped.why, Catch::Contains("stability cap"));
  CHECK(c.local_damping == 0.7);  // LabSettings default: no damping data
  CHECK(c.d_mean == 1e-3);
  CHECK(c.particles_across == Approx(25));
  CHECK_THAT(c.why, Catch::Contains("damping: no convergence data"));
  CHECK_THAT(c.why, Catch::Contains("add up to at most about 2.50%"));
  const nlohmann::json j = to_json(c);
  for (const char* key : {"loading_speed", "dt_factor", "d_mean", "local_damping", "why", "tolerance", "knobs",
                          "particles_across", "strain_rate", "inertial_number", "smaller_side"})
    CHECK(j.contains(key));
  CHECK(j["knobs"]["loading_speed"]["cost_ratio"].get<double>() == Approx(2.0));
  CHECK(j["loading"] == "fixed");  // the only control with data
  CHECK(j["knobs"]["loading_speed"]["loading"] == "fixed");
  CHECK(j["knobs"]["dt_factor"]["error"].get<double>() == Approx(0.015));
  CHECK(j["knobs"]["dt_factor"]["seeds"].get<int>() == 1);
  CHECK(j["knobs"]["dt_factor"]["resolved"].get<bool>() == false);  // one seed: no standard error
}

TEST_CASE("a summary table prints each outcome in its catalogue unit: E in GPa, strengths in MPa, nu plain") {
  std::vector<RunRecord> rs;
  for (double v : {0.05, 0.1})
    rs.push_back(run(Knob::loading_speed, v, 1,
                     {{"E", 2.8e8 * (1 + v)}, {"nu", 0.3}, {"ucs", 2.16e6}, {"crack_init_stress", 1.1e6}}, 1e6 / v, 1 / v));
  const std::string table = format_summary(summarize("ucs", Knob::loading_speed, rs));
  CAPTURE(table);
  CHECK_THAT(table, Catch::Contains("E GPa") && Catch::Contains("ucs MPa") && Catch::Contains(" nu "));
  CHECK_THAT(table, Catch::Contains("0.294+-0") && Catch::Contains("2.16+-0") && Catch::Contains("0.3+-0"));
  CHECK_THAT(table, Catch::Contains("crack_init_stress MPa") && Catch::Contains("1.1+-0"));
}

TEST_CASE("given outcomes replace the convergence outcomes: each must be one the test reports") {
  CHECK(outcomes_of_interest("ucs", {"failures_total", "ucs"}) == std::vector<std::string>{"failures_total", "ucs"});
  CHECK(outcomes_of_interest("ucs") == dem::lab::lab_test("ucs", "x").convergence_outcomes);
  CHECK_THROWS_AS(outcomes_of_interest("ucs", {"tensile"}), dem::InputError);
  CHECK_THROWS_WITH(outcomes_of_interest("ucs", {"tensile"}),
                    Catch::Contains("--outcomes") && Catch::Contains("'tensile'") && Catch::Contains("failures_total"));
  // The failures rise by 10 % at the faster rate while UCS stays: measured only when asked for.
  std::vector<RunRecord> rs;
  for (std::uint64_t seed : {1, 2})
    for (double v : {0.05, 0.1})
      rs.push_back(run(Knob::loading_speed, v, seed,
                       {{"E", 2.8e8}, {"nu", 0.3}, {"ucs", 2.16e6}, {"crack_init_stress", 1.1e6},
                        {"failures_total", (v > 0.06 ? 110.0 : 100.0) * static_cast<double>(seed)}},
                       1e6 / v, 1 / v));
  const KnobSummary plain = summarize("ucs", Knob::loading_speed, rs, 0.05);
  CHECK(plain.settings.at(1).error == 0.0);
  CHECK(plain.settings.at(1).paired.count("failures_total") == 0);
  const KnobSummary failures = summarize("ucs", Knob::loading_speed, rs, 0.05, {"ucs", "failures_total"});
  CHECK(failures.outcomes == std::vector<std::string>{"ucs", "failures_total"});
  CHECK(failures.settings.at(1).worst == "failures_total");
  CHECK(failures.settings.at(1).error == Approx(0.10));
  CHECK(failures.settings.at(1).paired.at("failures_total").difference == Approx(15.0));  // 10 and 20 more
}

TEST_CASE("knob names parse and print; unknown ones are refused; a test's outcomes of interest are its convergence outcomes") {
  for (Knob k : all_knobs()) CHECK(parse_knob(to_string(k)) == k);
  CHECK_THROWS_WITH(parse_knob("speed"), Catch::Contains("loading_speed"));
  CHECK(to_string(Knob::local_damping) == "local_damping");  // the lab setting's own name
  CHECK(knob_label(Knob::local_damping) == "local damping");
  CHECK_THROWS_WITH(parse_knob("damping"), Catch::Contains("is now 'local_damping'"));
  CHECK(to_string(Knob::loading_speed) == "loading_speed");
  CHECK(knob_label(Knob::loading_speed) == "loading speed (m/s)");
  CHECK_THROWS_WITH(parse_knob("loading_rate"), Catch::Contains("is now 'loading_speed'"));
  CHECK_THROWS_WITH(parse_knob("loading_rate", "--knob"), Catch::StartsWith("--knob 'loading_rate'"));
  CHECK(outcomes_of_interest("ucs") == std::vector<std::string>{"E", "nu", "ucs", "crack_init_stress"});
  CHECK(outcomes_of_interest("brazilian") == std::vector<std::string>{"tensile"});
  CHECK(outcomes_of_interest("direct_shear") ==
        std::vector<std::string>{"peak_stress", "crack_init_stress", "residual_stress", "failures_tension_side",
                                 "failures_compression_side"});
  CHECK_THROWS_AS(outcomes_of_interest("triaxial"), dem::InputError);
}

namespace {

// Per seed an exact line in the speed: tensile = a_seed (1 + 2 v) MPa, a_seed = 1.0, 1.1, 1.2
// (spread 0.1 MPa); at 0.0125, 0.025, 0.05 m/s, plus 0.4 m/s off the line (+50 %), which the
// limit must ignore.
std::vector<RunRecord> linear_rate_runs(double spread = 0.1e6) {
  std::vector<RunRecord> rs;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const double a = 1.0e6 + spread * static_cast<double>(seed - 1);
    for (double v : {0.0125, 0.025, 0.05}) rs.push_back(run(Knob::loading_speed, v, seed, {{"tensile", a * (1 + 2 * v)}}, 1e6 / v));
    rs.push_back(run(Knob::loading_speed, 0.4, seed, {{"tensile", a * 1.5}}, 1e6 / 0.4));
  }
  return rs;
}

}  // namespace

TEST_CASE("with two fixed speeds or more the reference is the zero-rate limit, extrapolated per seed") {
  const KnobSummary s = summarize("brazilian", Knob::loading_speed, linear_rate_runs());
  CHECK(s.reference_value == kZeroRate);
  const Setting& z = s.reference();
  CHECK(z.extrapolated);
  CHECK(z.value == 0.0);
  CHECK(z.seeds == 3);
  // The intercepts are a_seed exactly: the line through the three slowest speeds.
  CHECK(z.per_seed.at("tensile").at(1) == Approx(1.0e6));
  CHECK(z.per_seed.at("tensile").at(3) == Approx(1.2e6));
  CHECK(z.mean.at("tensile") == Approx(1.1e6));
  CHECK(z.scatter.at("tensile") == Approx(0.1e6));
  // 0.025 m/s: mean 1.1 (1 + 0.05) = 1.155 MPa, 5 % above the limit; paired: 5 % of a_seed / 1.1.
  const Setting& mid = s.settings[2];
  REQUIRE(mid.value == 0.025);
  CHECK(mid.error == Approx(0.05));
  CHECK(mid.error_scatter() == Approx(0.05 * 0.1 / 1.1));  // sd over seeds of 0.05 a_seed / 1.1e6
  CHECK(mid.paired_seeds() == 3);
  // No cost of its own: ratios are taken against the slowest fixed rate that was run.
  CHECK(s.cost_reference().value == 0.0125);
  CHECK(z.particle_steps == 0.0);
  // The slowest speed alone is the reference when it is the only fixed one.
  std::vector<RunRecord> one;
  for (const RunRecord& r : linear_rate_runs())
    if (r.value == 0.05) one.push_back(r);
  CHECK(default_reference(Knob::loading_speed, one) == 0.05);
  CHECK_THROWS_WITH(summarize("brazilian", Knob::loading_speed, one, kZeroRate), Catch::Contains("two speeds"));
}

TEST_CASE("the zero-rate limit uses the slowest three speeds only, and a seed needs two of them") {
  std::vector<RunRecord> rs = linear_rate_runs();
  // A fourth seed run only at 0.0125 and 0.4 m/s has one point among the slowest three: no limit.
  rs.push_back(run(Knob::loading_speed, 0.0125, 4, {{"tensile", 9e6}}, 1e8));
  rs.push_back(run(Knob::loading_speed, 0.4, 4, {{"tensile", 9e6}}, 2.5e6));
  const KnobSummary s = summarize("brazilian", Knob::loading_speed, rs);
  CHECK(s.reference().seeds == 3);
  CHECK(s.reference().mean.at("tensile") == Approx(1.1e6));  // 0.4 m/s (+50 %) did not bend the line
}

namespace {

// A study of two controls: fixed at 0.0125..0.05 (exact lines as above) and elastic_fast at
// 0.025 and 0.05, each with the error and cost given (errors against the zero-rate limit). The
// packings scatter by `spread`: by default 1 % of the strength, a seed standard error (0.5 %)
// under the 2 % tolerance.
KnobSummary two_controls(double ef_error_025, double ef_error_05, double spread = 0.01e6) {
  std::vector<RunRecord> rs = linear_rate_runs(spread);
  std::erase_if(rs, [](const RunRecord& r) { return r.value == 0.4; });
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const double a = 1.0e6 + spread * static_cast<double>(seed - 1);
    rs.push_back(run(Knob::loading_speed, 0.025, seed, {{"tensile", a * (1 + ef_error_025)}}, 0.5e6 / 0.025, 1.0,
                     "elastic_fast"));
    rs.push_back(run(Knob::loading_speed, 0.05, seed, {{"tensile", a * (1 + ef_error_05)}}, 0.5e6 / 0.05, 1.0,
                     "elastic_fast"));
  }
  return summarize("brazilian", Knob::loading_speed, rs);
}

}  // namespace

TEST_CASE("loading controls are series of one study, measured against the fixed-rate reference") {
  const KnobSummary s = two_controls(0.01, 0.015);
  // zero-rate limit, fixed 0.0125 0.025 0.05, elastic_fast 0.025 0.05.
  REQUIRE(s.settings.size() == 6);
  CHECK(s.settings[0].extrapolated);
  CHECK(s.settings[3].loading == "fixed");
  CHECK(s.settings[4].loading == "elastic_fast");
  CHECK(s.settings[4].value == 0.025);
  CHECK(s.settings[4].error == Approx(0.01));
  CHECK_FALSE(s.settings[4].reference);
  // Fixed: 2.5 % at 0.0125, 5 % at 0.025, 10 % at 0.05. Within 2 %: elastic_fast 0.025 (1 %) and
  // 0.05 (1.5 %); 0.05 is the cheaper, 8e7 / 1e7 = 8x fewer particle-steps than fixed 0.0125.
  const Choice c = choose(s, 0.02);
  CHECK(c.loading == "elastic_fast");
  CHECK(c.value == 0.05);
  CHECK(c.error == Approx(0.015));
  CHECK(c.cost_ratio == Approx(8.0));
  CHECK_THAT(c.why, Catch::Contains("with elastic_fast loading") && Catch::Contains("zero-rate limit") &&
                        Catch::Contains("than the slowest fixed rate 0.0125"));
  // A series is judged between its own settings and the reference: elastic_fast 0.025 outside
  // (3 %) bars elastic_fast 0.05 (1.5 %), and fixed has nothing inside 2 %.
  const Choice barred = choose(two_controls(0.03, 0.015), 0.02);
  CHECK(barred.loading == "fixed");
  CHECK(barred.value == 0.0125);
  CHECK_FALSE(barred.resolved);
  CHECK_THAT(barred.why, Catch::Contains("no setting is within 2.00% of the zero-rate limit") &&
                             Catch::Contains("not 0.05 with elastic_fast loading (1.50% in tensile, but a setting nearer"));
  // Within 3 %, fixed 0.0125 (2.5 %) and elastic_fast 0.025 (3 %) qualify, and 0.05 (1.5 %)
  // beyond it: the cheapest is elastic_fast 0.05.
  const Choice wide = choose(two_controls(0.03, 0.015), 0.031);
  CHECK(wide.loading == "elastic_fast");
  CHECK(wide.value == 0.05);
  // chosen settings carry the control with the speed.
  const ChosenSettings cs = choose_settings("brazilian", {s}, 0.02, 0.025);
  CHECK(cs.loading == "elastic_fast");
  CHECK(cs.loading_speed == 0.05);
  CHECK(to_json(cs)["loading"] == "elastic_fast");
  // A reference given as a speed is the fixed-rate setting there, not elastic_fast at that speed.
  std::vector<RunRecord> rs = linear_rate_runs();
  rs.push_back(run(Knob::loading_speed, 0.025, 1, {{"tensile", 5e6}}, 1, 1, "elastic_fast"));
  const KnobSummary given = summarize("brazilian", Knob::loading_speed, rs, 0.025);
  CHECK(given.reference().loading == "fixed");
  CHECK(given.reference().mean.at("tensile") == Approx(1.1e6 * 1.05));
}

TEST_CASE("choose --keep: knobs without data keep an earlier file's choice and its fields, studied ones are new") {
  const double ref = 1.0e6;
  const ChosenSettings c =
      choose_settings("brazilian", {knob_of(Knob::loading_speed, {{0.025, ref, 40e6}, {0.05, ref * 1.01, 20e6}}, 0.025)},
                      0.02, 0.025);
  const nlohmann::json earlier = {{"test", "brazilian"},
                                  {"loading_speed", 0.01},
                                  {"strain_rate", 0.4},
                                  {"dt_factor", 0.5},
                                  {"local_damping", 0.6},
                                  {"d_mean", 5e-4},
                                  {"particles_across", 50},
                                  {"knobs",
                                   {{"loading_speed", {{"value", 0.01}}},
                                    {"dt_factor", {{"value", 0.5}, {"reference", 0.1}}},
                                    {"local_damping", {{"value", 0.6}}},
                                    {"resolution", {{"value", 50}}}}}};
  const nlohmann::json j = keep_unstudied_knobs(to_json(c), earlier, "old.json");
  CHECK(j["loading_speed"] == 0.05);  // studied here: the new choice
  CHECK(j["knobs"]["loading_speed"]["value"] == 0.05);
  CHECK(j["dt_factor"] == 0.5);  // kept, not the lab default 0.2
  CHECK(j["knobs"]["dt_factor"]["reference"] == 0.1);
  CHECK(j["local_damping"] == 0.6);
  CHECK(j["d_mean"] == 5e-4);
  CHECK(j["particles_across"] == 50);
  CHECK_THAT(j["why"].get<std::string>(), Catch::Contains("dt_factor: no data in this database, kept from old.json") &&
                                              Catch::Contains("resolution: no data in this database, kept from old.json") &&
                                              !Catch::Contains("lab default kept"));
  nlohmann::json other = earlier;
  other["test"] = "ucs";
  CHECK_THROWS_WITH(keep_unstudied_knobs(to_json(c), other, "old.json"), Catch::Contains("old.json") && Catch::Contains("brazilian"));
}

TEST_CASE("an outcome whose seed standard error exceeds the tolerance is held to that standard error") {
  // Packings 1.0, 1.1, 1.2 MPa: sd 0.1 MPa about the limit's mean 1.1, a standard error over 3
  // seeds of 0.1 / 1.1 / sqrt(3) = 5.25 %. elastic_fast 0.025 at 3 % and 0.05 at 4 % are then
  // inside, although both exceed the 2 % tolerance; fixed 0.05 (10 %) stays outside.
  const KnobSummary s = two_controls(0.03, 0.04, 0.1e6);
  const double se = 0.1 / 1.1 / std::sqrt(3.0);
  CHECK(outcome_allowance(s.reference(), "tensile", 0.02) == Approx(se));
  CHECK(outcome_allowance(s.reference(), "tensile", 0.08) == Approx(0.08));  // the tolerance where larger
  const Choice c = choose(s, 0.02);
  CHECK(c.loading == "elastic_fast");
  CHECK(c.value == 0.05);
  CHECK(c.error == Approx(0.04));
  CHECK(c.allowance == Approx(se));
  CHECK_THAT(c.why, Catch::Contains("tensile allowed its seed standard error 5.25%"));
  // Resolved against the allowance: 4 % + 2 x its paired standard error (0.2 %) < 5.25 %.
  CHECK(c.resolved);
  // At the tight spread the same errors are outside 2 %, and the slowest fixed rate is taken.
  const Choice tight = choose(two_controls(0.03, 0.04), 0.02);
  CHECK(tight.loading == "fixed");
  CHECK_FALSE(tight.resolved);
  CHECK(tight.allowance == Approx(0.02));
}
