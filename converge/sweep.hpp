#pragma once
// A convergence study recorded in the results database: one campaign (kind 'convergence',
// name "converge <scene> <knob>", spec = the base scene and the knob) per scene and knob, one
// run per (knob value, seed). The run key hashes the whole run configuration and the code
// version, so a repeated study skips the complete runs and a changed one adds new runs.
#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "converge/convergence.hpp"
#include "converge/runner.hpp"
#include "store/results_db.hpp"

namespace dem::converge {

struct SweepRequest {
  BaseSpec base;
  Knob knob = Knob::loading_speed;
  std::vector<double> values;
  std::vector<std::uint64_t> seeds{1, 2};
  // lab.loading names, each run at every value and seed (a loading_speed study compares the
  // controls against one reference); empty: the base's loading.
  std::vector<std::string> loadings;
  double inertial_threshold = 0;  // 0: kQuasiStaticInertialNumber
};

struct SweepReport {
  std::int64_t campaign_id = 0;
  int ran = 0, skipped = 0, failed = 0, busy = 0, stopped = 0;
  std::vector<std::string> warnings;  // quasi-static warnings and failures, one line each
};

std::string campaign_name(const std::string& test, Knob knob);
std::string run_key(const RunConfig& c, const std::string& code_version);

// Runs every (value, seed) that is not complete yet and records it: outcomes (the runner's, plus
// knob_value, d_mean, dt_factor, loading_speed, local_damping, strain_rate, inertial_number,
// quasi_static (1/0) and quasi_static_threshold (the I it was judged against), particle_steps), wall time, particles, steps and the stress curve. A run
// that throws is recorded as failed with its error (and retried by the next call). log: one
// line per run (nullptr: quiet). stop (set by a signal): no further run is claimed; the running
// one finishes and is recorded, and the report says how many were left (`stopped`).
SweepReport run_sweep(store::ResultsDb& db, const SweepRequest& request, const Runner& runner,
                      std::ostream* log, const std::string& code_version, const std::atomic<bool>* stop = nullptr);

// Complete runs of the test's convergence campaigns (all knobs, or one), by run id.
std::vector<RunRecord> load_runs(const store::ResultsDb& db, const std::string& test, std::optional<Knob> knob = {});

// One summary per (knob, campaign) of the test, knobs in all_knobs() order. references:
// the reference value of a knob (default: default_reference); outcomes: those measured
// (default: the test's convergence outcomes).
std::vector<KnobSummary> summarize_test(const store::ResultsDb& db, const std::string& test,
                                         const std::map<Knob, double>& references = {},
                                         const std::vector<std::string>& outcomes = {});

// Per knob the summary of its latest campaign (highest id): what `choose` reads.
std::vector<KnobSummary> latest_per_knob(const std::vector<KnobSummary>& summaries);

}  // namespace dem::converge
