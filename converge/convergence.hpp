#pragma once
// Speed against accuracy (docs/speed-accuracy.md): the analysis of a convergence study, free of
// I/O. A study varies one knob of a lab test (resolution, time-step factor, loading speed or
// local damping) from the defaults, over several packing seeds; each setting's error is measured
// against the highest-fidelity setting (the reference), and the cheapest setting within a
// tolerance is chosen.
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/lab/convergence_knob.hpp"

namespace dem::converge {

// The reference value of the loading_speed knob that means the zero-rate limit: per seed, each
// outcome of interest extrapolated to speed 0 along the least-squares line through the (up to
// three) slowest fixed-rate settings (Richardson extrapolation of a first-order rate error).
inline constexpr double kZeroRate = 0.0;
inline constexpr int kZeroRatePoints = 3;

// The loading control a run used, as lab.loading names it (fixed, elastic_fast, ...). A
// loading_speed study may run several: each is a series of its own, measured against the same
// reference. fixed_loading(): the name of Loading::fixed, the control of the reference.
const std::string& fixed_loading();

// Tests are named as in the lab registry (engine/lab/lab_registry.hpp): ucs, brazilian, direct_shear.
// Knobs as in their one table (engine/lab/convergence_knob.hpp).
using lab::Knob;
using lab::all_knobs;
using lab::knob_label;
using lab::knob_names;
using lab::parse_knob;
using lab::to_string;

// The outcomes whose error is measured: the test's convergence outcomes (its registry entry), or
// the given ones, each checked to be an outcome of the test (InputError naming `where`).
std::vector<std::string> outcomes_of_interest(const std::string& test, const std::vector<std::string>& given = {},
                                              const std::string& where = "--outcomes");

// One finished run (as stored in the results database, or made by a test).
struct RunRecord {
  std::int64_t campaign_id = 0;
  Knob knob = Knob::loading_speed;
  double value = 0;  // the knob's value
  std::string loading = fixed_loading();
  std::uint64_t seed = 0;
  std::map<std::string, double> outcomes;  // every stored number: E, ucs, ..., d_mean, inertial_number
  double wall_s = 0;
  double particle_steps = 0;  // particles * steps
};

// A setting's difference from the reference in one outcome, paired by seed (every setting runs
// the same packings): d_seed = x_seed - x_ref,seed over the seeds both have. The packings' own
// scatter is larger and mostly cancels in d.
struct PairedError {
  double difference = 0;  // mean of d (the outcome's SI unit; a count for failures)
  double mean = 0;        // mean of d / |mean_ref|: the signed relative error
  double scatter = 0;     // sample sd of d / |mean_ref| over the seeds (0 for fewer than two)
  int seeds = 0;          // seeds shared with the reference
  // Standard error of `mean` (0 for fewer than two seeds).
  double se() const { return seeds >= 2 ? scatter / std::sqrt(static_cast<double>(seeds)) : 0.0; }
};

// One knob value of one loading control, over its seeds.
struct Setting {
  double value = 0;
  std::string loading = fixed_loading();
  // The zero-rate limit (value kZeroRate): no runs of its own, every mean and per-seed value
  // extrapolated from the fixed-rate settings; no cost.
  bool extrapolated = false;
  int seeds = 0;
  std::map<std::string, double> mean, scatter;  // every outcome; scatter: sample sd over seeds (0 for one)
  std::map<std::string, double> rel_error;      // outcomes of interest: |mean - mean_ref| / |mean_ref|
  std::map<std::string, double> rel_scatter;    // outcomes of interest: scatter / |mean_ref|
  std::map<std::string, std::map<std::uint64_t, double>> per_seed;  // outcomes of interest by seed
  std::map<std::string, PairedError> paired;  // outcomes of interest: the difference from the reference
  double error = 0;          // largest rel_error over the outcomes of interest
  std::string worst;         // the outcome giving `error`
  double wall_s = 0, particle_steps = 0;  // means over seeds
  bool reference = false;
  // Seed scatter of the error of `worst` (the chart's error bar): its paired scatter, 0 with
  // fewer than two seeds shared with the reference; and the number of those seeds.
  double error_scatter() const { return paired.at(worst).scatter; }
  int paired_seeds() const { return paired.at(worst).seeds; }
  // Mean CPU seconds of the runs (the cpu_s outcome), else the wall time: the chart's cost axis.
  double run_time() const {
    auto it = mean.find("cpu_s");
    return it != mean.end() && it->second > 0 ? it->second : wall_s;
  }
};

struct KnobSummary {
  std::string test = "ucs";
  Knob knob = Knob::loading_speed;
  std::int64_t campaign_id = 0;
  double reference_value = 0;
  std::vector<std::string> outcomes;  // of interest
  std::vector<Setting> settings;      // fixed loading first, then each other control; by knob value, ascending
  const Setting& reference() const;
  // The setting the cost ratios are taken against: the reference, or for the zero-rate limit
  // the slowest fixed-rate setting (the slowest one run).
  const Setting& cost_reference() const;
};

// The highest-fidelity value among the runs: the zero-rate limit (kZeroRate) when there are
// fixed-rate runs at two speeds or more, else the slowest fixed loading rate; smallest time-step
// factor, finest resolution (smallest d_mean outcome), lowest damping (the least artificial force;
// damping has no cost ordering, pass --reference to compare against another value). A given
// reference other than kZeroRate is a fixed-rate setting.
double default_reference(Knob knob, const std::vector<RunRecord>& runs);

// Groups the runs (all of one knob) by value, averages over seeds and measures each setting's
// error against the reference value (given, else default_reference). Throws InputError when the
// reference has no runs (the zero-rate limit: fewer than two fixed speeds) or a run lacks an
// outcome of interest. outcomes: those measured (outcomes_of_interest's default when empty).
KnobSummary summarize(const std::string& test, Knob knob, const std::vector<RunRecord>& runs,
                      std::optional<double> reference = {}, const std::vector<std::string>& outcomes = {});

// Pareto front of (cost, error) points: indices of the points that no other point beats in
// both (<= in both and < in one), by ascending cost. Equal points are both kept.
struct CostError {
  double cost = 0, error = 0;
};
std::vector<std::size_t> pareto_front(const std::vector<CostError>& points);

// The cheapest setting of one knob inside the tolerance. A setting is inside when each outcome of
// interest has a relative error within the tolerance, or within that outcome's seed standard
// error at the reference where that is larger (outcome_allowance). A value qualifies when it and
// every value of its loading control between it and the reference are inside (so a lucky
// fast setting beyond a failing slower one is not taken); among those the one with the fewest
// particle-steps wins, whatever its control (for the loading rate: the fastest). A reference
// that was run always qualifies; when the zero-rate limit is the reference and nothing is
// within the tolerance, the slowest fixed rate is taken and marked not resolved.
struct Choice {
  Knob knob = Knob::loading_speed;
  double value = 0, reference_value = 0;
  std::string loading = fixed_loading();  // the loading control of the chosen setting
  double error = 0, error_scatter = 0;  // of the chosen setting
  // The standard error of `error` (error_scatter / sqrt(seeds), 0 with fewer than two seeds),
  // and whether the data show the choice inside the tolerance: error + 2 standard errors <=
  // tolerance. A choice within the tolerance by its mean only is kept (the rule has always
  // been the mean) but says that more seeds are needed to trust it.
  double error_se = 0;
  int seeds = 0;
  bool resolved = true;
  // The outcome nearest its allowance, and that allowance: the tolerance, or the outcome's seed
  // standard error at the reference where that is larger (sd / sqrt(seeds) of the reference).
  std::string worst;
  double allowance = 0;
  // cost_reference() particle-steps / chosen particle-steps, and the same for the run time
  // (Setting::run_time: CPU s, else wall).
  double cost_ratio = 1;
  double time_ratio = 1;
  std::map<std::string, double> mean;  // the chosen setting's outcome means
  std::string why;
};
// max_value: candidates above it are not taken (the time-step cap below); the reference is
// taken regardless.
Choice choose(const KnobSummary& s, double tolerance, double max_value = std::numeric_limits<double>::infinity());

PairedError paired_error(const Setting& s, const Setting& ref, const std::string& outcome);
// What choose allows an outcome: max(tolerance, the reference's seed standard error of it).
double outcome_allowance(const Setting& ref, const std::string& outcome, double tolerance);

// The largest time-step factor choose_settings takes, whatever its error: the stability map of
// docs/speed-accuracy.md has the lab's bonded packing with local damping 0.7 fail at f = 0.82
// (and the UCS test give nonsense at 0.9), with a sharp cliff rather than a growing error, so
// a factor just under the cliff is not safe for another packing. 0.5 keeps a margin of 1.6.
inline constexpr double kMaxChosenDtFactor = 0.5;

// The chosen settings of a test, as results/convergence/chosen-<test>.json:
// {"test", "tolerance", "loading_speed" (m/s), "loading" (the control chosen with it),
//  "dt_factor", "local_damping", "d_mean" (m),
//  "particles_across" (smaller side / d_mean), "smaller_side" (m, of the study's specimen),
//  "strain_rate" (1/s) and "inertial_number" of the chosen loading speed (0 without rate data),
//  "why" (text), "knobs": {knob: {value, reference, error, error_scatter, worst_outcome,
//  cost_ratio, time_ratio, why}}}
// A knob without data keeps the lab default (LabSettings, d_mean 1 mm) and says so in "why".
// loading_speed and d_mean are for the study's specimen: for another specimen keep the strain
// rate (speed = strain_rate * gauge) and particles_across (d_mean = side / particles_across).
struct ChosenSettings {
  std::string test = "ucs";
  double tolerance = 0.02;
  double loading_speed = 0, dt_factor = 0, local_damping = 0, d_mean = 0, particles_across = 0;
  std::string loading = fixed_loading();
  double smaller_side = 0, strain_rate = 0, inertial_number = 0;
  std::vector<Choice> choices;  // the knobs with data
  std::string why;
};
// summaries: at most one per knob (the caller picks the campaign). smaller_side: the specimen's
// smaller side (m), to turn d_mean into particles across.
ChosenSettings choose_settings(const std::string& test, const std::vector<KnobSummary>& summaries, double tolerance,
                               double smaller_side, double max_dt_factor = kMaxChosenDtFactor);
nlohmann::json to_json(const ChosenSettings& c);

// A chosen-settings JSON with the knobs it has no data for taken from an earlier chosen file of
// the same test (`dem converge choose --keep FILE`): each such knob's entry and its top-level
// fields (loading_speed: loading_speed, loading, strain_rate, inertial_number; resolution:
// d_mean, particles_across, smaller_side; the others their own), and a "why" that says where
// they came from. InputError naming `source` when the file is of another test.
nlohmann::json keep_unstudied_knobs(nlohmann::json chosen, const nlohmann::json& earlier, const std::string& source);

// Table of a summary for the terminal.
std::string format_summary(const KnobSummary& s);
nlohmann::json to_json(const KnobSummary& s);

}  // namespace dem::converge
