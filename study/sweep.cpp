#include "study/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <ostream>
#include <set>
#include <thread>

#include "common/code_identity.hpp"
#include "common/format.hpp"
#include "common/stable_hash.hpp"
#include "runs/lab_record.hpp"

namespace dem::study {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const auto total = static_cast<long long>(std::llround(s));
  char buf[64];
  if (total >= 3600)
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", total / 3600, (total / 60) % 60);
  else if (total >= 60)
    std::snprintf(buf, sizeof buf, "%lldm%02llds", total / 60, total % 60);
  else
    std::snprintf(buf, sizeof buf, "%llds", total);
  return buf;
}


// Progress lines on stderr, shared by the workers.
class Reporter {
 public:
  Reporter(std::ostream* out, std::size_t total, int workers, double interval_s, double step)
      : out_(out), total_(total), workers_(std::max(1, workers)), interval_s_(interval_s), step_(step),
        not_started_(total) {}

  void start(std::size_t index, const RunPlan& plan, std::int64_t run_id, int attempt, int threads) {
    std::lock_guard lock(mutex_);
    --not_started_;
    Slot& s = slots_[index];
    s.label = plan.label();
    s.t0 = Clock::now();
    s.last_print = s.t0;
    s.max_displacement = plan.setup.lab.max_strain * (plan.setup.spec.contains("width") ? plan.setup.spec.at("width").get<double>() : 1.0);
    line(index, "start " + s.label + " (run " + std::to_string(run_id) + ", attempt " + std::to_string(attempt) +
                    ", " + std::to_string(threads) + (threads == 1 ? " thread)" : " threads)"));
  }

  void skip(std::size_t index, const RunPlan& plan, const std::string& why) {
    std::lock_guard lock(mutex_);
    --not_started_;
    ++done_;
    line(index, why + " " + plan.label());
  }

  void update(std::size_t index, const lab::ProgressPoint& p) {
    std::lock_guard lock(mutex_);
    auto it = slots_.find(index);
    if (it == slots_.end()) return;
    Slot& s = it->second;
    s.fraction = s.max_displacement > 0 ? std::clamp(p.x / s.max_displacement, 0.0, 1.0) : 0.0;
    // A line per `step_` of the run's way to its strain limit, at most one per interval: a
    // paper-scale campaign logs a few lines per run, not one every few seconds.
    if (seconds_since(s.last_print) < interval_s_ || s.fraction < s.printed_fraction + step_) return;
    s.last_print = Clock::now();
    s.printed_fraction = s.fraction;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s x=%.4g stress=%.4g MPa failures=%lld | %zu/%zu done, ETA %s", s.label.c_str(),
                  p.x, p.stress * 1e-6, static_cast<long long>(p.failures), done_,
                  total_, eta_text().c_str());
    line(index, buf);
  }

  void finish(std::size_t index, const std::string& what, double wall_s, bool count_time) {
    std::lock_guard lock(mutex_);
    ++done_;
    if (count_time) walls_.push_back(wall_s);
    slots_.erase(index);
    line(index, what + " in " + duration_text(wall_s) + " | " + std::to_string(done_) + "/" + std::to_string(total_) +
                    " done, ETA " + eta_text());
  }

  void note(const std::string& text) {
    std::lock_guard lock(mutex_);
    if (out_) *out_ << "study: " << text << "\n" << std::flush;
  }

 private:
  struct Slot {
    std::string label;
    Clock::time_point t0, last_print;
    double max_displacement = 0, fraction = 0, printed_fraction = 0;
  };

  // Until a run has finished, runs are assumed to go to their strain limit; most stop earlier
  // (the residual or the post-peak stop), so the estimate is then an upper bound and says so.
  std::string eta_text() const { return (walls_.empty() ? "at most " : "") + duration_text(eta()); }

  // Remaining work (runs not started plus the unfinished share of running ones) times the
  // mean run time, spread over the workers.
  double eta() const {
    double mean = std::numeric_limits<double>::quiet_NaN();
    if (!walls_.empty()) {
      double sum = 0;
      for (double w : walls_) sum += w;
      mean = sum / static_cast<double>(walls_.size());
    } else {
      double sum = 0;
      int n = 0;
      for (const auto& [i, s] : slots_)
        if (s.fraction > 0.02) {
          sum += seconds_since(s.t0) / s.fraction;
          ++n;
        }
      if (n > 0) mean = sum / n;
    }
    double remaining = static_cast<double>(not_started_);
    for (const auto& [i, s] : slots_) remaining += 1.0 - s.fraction;
    if (remaining <= 0) return 0;
    return remaining * mean / workers_;
  }

  void line(std::size_t index, const std::string& text) {
    if (!out_) return;
    *out_ << "study: [" << index + 1 << "/" << total_ << "] " << text << "\n" << std::flush;
  }

  std::ostream* out_;
  std::size_t total_;
  int workers_;
  double interval_s_, step_;
  std::mutex mutex_;
  std::map<std::size_t, Slot> slots_;
  std::vector<double> walls_;
  std::size_t not_started_ = 0, done_ = 0;
};

}  // namespace

WorkerPlan plan_workers(std::size_t runs, int cores) {
  cores = std::max(1, cores);
  if (runs == 0) return {1, cores};
  if (runs >= static_cast<std::size_t>(cores)) return {cores, 1};
  const int workers = static_cast<int>(runs);
  return {workers, cores / workers};
}

std::size_t SweepReport::count(RunOutcome o) const {
  return static_cast<std::size_t>(std::count_if(runs.begin(), runs.end(), [o](const RunStatus& s) { return s.outcome == o; }));
}

int SweepReport::exit_code() const {
  if (interrupted) return 130;
  return count(RunOutcome::failed) > 0 ? 1 : 0;
}

nlohmann::json SweepReport::to_json() const {
  nlohmann::json j;
  j["workers"] = workers.workers;
  j["threads_per_run"] = workers.threads_per_run;
  j["interrupted"] = interrupted;
  nlohmann::json counts = nlohmann::json::object();
  for (auto o : {RunOutcome::complete, RunOutcome::already_complete, RunOutcome::busy, RunOutcome::failed,
                 RunOutcome::interrupted, RunOutcome::lost, RunOutcome::not_started})
    counts[to_string(o)] = count(o);
  j["counts"] = counts;
  j["runs"] = nlohmann::json::array();
  for (const auto& r : runs) {
    nlohmann::json e = {{"index", r.index}, {"run_key", r.run_key}, {"label", r.label},
                        {"outcome", to_string(r.outcome)}, {"attempt", r.attempt}, {"wall_s", r.wall_s}};
    e["run_id"] = r.run_id > 0 ? nlohmann::json(r.run_id) : nlohmann::json(nullptr);
    e["error"] = r.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.error);
    j["runs"].push_back(e);
  }
  j["exit_code"] = exit_code();
  return j;
}

std::string parameter_set_hash(const lab::MicroParams& p) { return stable_hash(lab::to_json(p).dump()).substr(0, 8); }

store::RunRequest run_request(const RunPlan& plan, std::int64_t campaign_id, const std::string& parameters_source) {
  store::RunRequest r;
  r.campaign_id = campaign_id;
  r.run_key = plan.run_key;
  r.scene = plan.scene;
  r.params = plan.params;
  r.alpha = plan.alpha_percent;
  if (plan.setup.spec.contains("normal_stress")) r.normal_stress = plan.setup.spec.at("normal_stress").get<double>();
  r.seed = static_cast<std::int64_t>(plan.seed);
  r.scale = plan.scale;
  r.parameter_set = parameter_set_hash(plan.micro);
  r.parameters_source = parameters_source;
  r.coordinates = plan.coordinates;
  for (const auto& [name, v] : plan.coordinates) {
    if (name == "seed") continue;
    r.group_key += (r.group_key.empty() ? "" : " ") + name + "=" +
                   (v.is_string() ? v.get<std::string>() : format_number(v.get<double>(), 12));
  }
  r.code = to_json(code_identity());
  return r;
}

store::RunResult run_planned(const RunPlan& planned, const LabRunner& runner, const PlannedRunSite& site,
                             const lab::ProgressHook& progress) {
  RunPlan plan = planned;
  plan.field_dir = site.field_root.empty() ? "" : (std::filesystem::path(site.field_root) / plan.run_key).string();
  if (!plan.field_dir.empty()) std::filesystem::create_directories(plan.field_dir);
  lab::RunContext context;
  context.threads = site.threads;
  context.cache_dir = site.cache_dir;
  context.progress = progress;
  return runs::to_run_result(runner(plan, context), site.threads, site.db_dir);
}

SweepReport run_sweep(store::ResultsDb& db, std::int64_t campaign_id, const std::vector<RunPlan>& runs,
                      const LabRunner& runner, const SweepOptions& options, const std::string& parameters_source) {
  SweepReport report;
  report.runs.resize(runs.size());
  for (std::size_t k = 0; k < runs.size(); ++k) {
    report.runs[k].index = k;
    report.runs[k].run_key = runs[k].run_key;
    report.runs[k].label = runs[k].label();
  }

  // Every run of the plan is in the database from the start (queued if new), so that `study
  // list` shows what is left; threads follow from the runs still to do.
  std::size_t todo = 0;
  for (const auto& r : runs) {
    const auto state = db.run_state(r.run_key);
    if (!state) db.enqueue_run(run_request(r, campaign_id, parameters_source));
    if (state != std::optional<std::string>("complete")) ++todo;
  }
  int cores = options.jobs > 0 ? options.jobs : options.cores;
  if (cores <= 0) cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  report.workers = options.coordinator ? WorkerPlan{options.coordinator->slots(), std::max(1, options.threads_per_run)}
                                       : plan_workers(todo, cores);
  const int threads = report.workers.threads_per_run;
  const PlannedRunSite where{threads, options.cache_dir, options.field_root,
                             std::filesystem::path(db.path()).parent_path()};

  Reporter reporter(options.progress, runs.size(), report.workers.workers, options.progress_interval_s,
                    options.progress_step);
  const auto stopped = [&] { return options.stop && options.stop->load(); };
  std::vector<store::QueueJob> jobs;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    store::QueueJob job;
    job.request = run_request(runs[k], campaign_id, parameters_source);
    job.run = [&, k](const store::Claim&) {
      const auto local = [&] {
        return run_planned(runs[k], runner, where, [&, k](const lab::ProgressPoint& p) {
          if (stopped()) throw store::RunInterrupted("interrupted at x = " + format_number(p.x, 4) + "; the next sweep runs it again");
          reporter.update(k, p);
        });
      };
      if (!options.coordinator) return local();
      return options.coordinator->run({{"index", k}, {"run_key", runs[k].run_key}}, local,
                                      [&, k](const cluster::Progress& p) { reporter.update(k, {p.x, p.stress, p.failures}); });
    };
    jobs.push_back(std::move(job));
  }
  store::QueueCallbacks callbacks;
  callbacks.started = [&](std::size_t k, const store::Claim& c) {
    report.runs[k].run_id = c.run_id;
    report.runs[k].attempt = c.attempt;
    reporter.start(k, runs[k], c.run_id, c.attempt, threads);
  };
  callbacks.finished = [&](std::size_t k, const store::JobReport& r) {
    RunStatus& status = report.runs[k];
    status.run_id = r.claim.run_id;
    status.attempt = r.claim.attempt;
    status.outcome = r.outcome;
    status.error = r.error;
    status.wall_s = r.wall_s;
    switch (r.outcome) {
      case RunOutcome::already_complete:
        reporter.skip(k, runs[k], "already complete (run " + std::to_string(r.claim.run_id) + "):");
        break;
      case RunOutcome::busy:
        reporter.skip(k, runs[k], "busy, held by another live worker (run " + std::to_string(r.claim.run_id) + "):");
        break;
      case RunOutcome::complete: reporter.finish(k, "complete " + status.label, r.wall_s, true); break;
      case RunOutcome::interrupted: reporter.finish(k, "interrupted " + status.label, r.wall_s, false); break;
      case RunOutcome::lost:
        reporter.finish(k, "taken over by another worker, result dropped: " + status.label, r.wall_s, false);
        break;
      default: reporter.finish(k, "FAILED " + status.label + ": " + r.error, r.wall_s, false);
    }
  };
  callbacks.warning = [&](const std::string& w) { reporter.note("warning: " + w); };
  store::run_jobs(&db, jobs, report.workers.workers, options.policy, options.stop, callbacks);
  report.interrupted = stopped() && std::any_of(report.runs.begin(), report.runs.end(), [](const RunStatus& s) {
                         return s.outcome == RunOutcome::not_started || s.outcome == RunOutcome::interrupted;
                       });
  return report;
}

}  // namespace dem::study
