#include "calibrate/evaluator.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <set>
#include <thread>

#include "calibrate/test_run.hpp"
#include "common/code_identity.hpp"
#include "common/format.hpp"
#include "common/splitmix64.hpp"
#include "engine/core/model_version.hpp"
#include "common/schema.hpp"
#include "engine/lab/lab_registry.hpp"
#include "store/run_queue.hpp"
#include "common/stable_hash.hpp"

namespace dem::calibrate {

namespace {

// The test's token in a calibration run key. A key is a content hash of what its run depends on,
// and a resumed calibration finds its stored runs by it; the ucs test's runs were keyed with its
// former scene name "uniaxial" (schema versions 1 to 4), and keep that token so that every stored
// evaluation stays found. Nothing shows it: the runs' scene is the test's name.
std::string key_token(const std::string& test) { return test == "ucs" ? "uniaxial" : test; }

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }



// The parameters as they enter the keys: numbers to 12 significant digits, options by name.
nlohmann::json key_params(const lab::MicroParams& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& f : lab::micro_schema().fields()) {
    if (!f.written(p)) continue;  // keys stored before the field existed stay valid
    j[f.name] = f.kind == schema::Kind::choice ? lab::micro_schema().text(p, f.name) : format_number(f.get(p), 12);
  }
  return j;
}

}  // namespace

// ---- shared state of the worker pool -------------------------------------------------------------

struct Evaluator::Shared {
  std::atomic<std::int64_t> model_calls{0};
};

struct Evaluator::Task {
  int pending = 0;  // index into the batch's pending evaluations
  std::string test;  // a registry lab test: "ucs" or "brazilian"
  std::uint64_t seed = 0;
  const lab::MicroParams* params = nullptr;
  std::optional<std::int64_t> evaluation_id;
  // results
  bool ok = false;
  bool executed = false, reused = false;
  std::string error;
  std::map<std::string, double> values;
  double finished_s = 0;  // since the batch started
};

struct Evaluator::Pending {
  int slot = 0;  // position in the returned vector
  EvaluationRecord record;
  std::optional<std::int64_t> evaluation_id;
  Clock::time_point t0;
};

Evaluator::Evaluator(const CalibrationSpec& spec, MacroModel model, EvaluatorOptions options)
    : spec_(spec), model_(std::move(model)), options_(std::move(options)), space_(spec), shared_(new Shared) {
  if (!model_.run) throw std::invalid_argument("Evaluator: the macro model has no run function");
  if (model_.id.empty()) throw std::invalid_argument("Evaluator: the macro model has no id");
  const nlohmann::json campaign = campaign_spec(spec_, model_.id);
  spec_hash_ = dem::stable_hash(campaign.dump());
  if (options_.db) {
    const std::string name = options_.campaign_name.empty() ? spec_.name : options_.campaign_name;
    campaign_id_ = options_.db->ensure_campaign("calibration", name, campaign, results_version(), to_json(code_identity()));
    // One process runs a calibration campaign at a time: a second one would replay the same
    // evaluations and race the first for their runs.
    lease_owner_ = options_.db->new_owner_token();
    const store::Lease lease = options_.db->acquire_lease(campaign_id_, lease_owner_, options_.stale_after_s);
    if (!lease.acquired) {
      lease_owner_.clear();
      throw CampaignBusy("calibration '" + name + "' is being run by process " + std::to_string(lease.pid) + " on " +
                         lease.host + " (its last heartbeat " + format_number(lease.heartbeat_age_s, 3) +
                         " s ago) in " + options_.db->path() +
                         ": wait for it to finish (it resumes from the same evaluations), or stop it first");
    }
  }
}

Evaluator::~Evaluator() {
  if (options_.db && !lease_owner_.empty()) {
    try {
      options_.db->release_lease(campaign_id_, lease_owner_);
    } catch (...) {  // a lease left behind goes stale
    }
  }
}

nlohmann::json Evaluator::campaign_spec(const CalibrationSpec& spec, const std::string& model_id) {
  return {{"calibration", identity_json(spec)}, {"model", model_id}, {"code_version", results_version()}};
}

std::string Evaluator::evaluation_key(const lab::MicroParams& p) const {
  std::string text = spec_hash_;
  const nlohmann::json params = key_params(p);
  for (const auto& [n, v] : params.items()) text += "|" + n + "=" + v.get<std::string>();
  return dem::stable_hash(text);
}

std::string Evaluator::run_key(const std::string& test, const lab::MicroParams& p, std::uint64_t seed) const {
  // A run is identified by its own sample and lab settings only, so that changing the other
  // test's settings does not rerun this one.
  const nlohmann::json identity = identity_json(spec_);
  nlohmann::json sample = identity["samples"][test];
  const nlohmann::json params = key_params(p);
  nlohmann::json lab = identity["lab"];
  lab.erase("ucs");
  lab.erase("brazilian");
  lab.update(identity["lab"][test]);
  const nlohmann::json key = {{"model", model_.id},   {"scene", key_token(test)}, {"sample", sample},
                              {"lab", lab},           {"params", params},          {"seed", seed},
                              {"code_version", results_version()}};
  return dem::stable_hash(key.dump());
}

std::int64_t Evaluator::model_calls() const { return shared_->model_calls.load(); }

std::optional<int> Evaluator::best() const {
  // A point meeting every tolerance beats any that does not, whatever their objectives.
  std::optional<int> best;
  for (const auto& r : history_) {
    if (!r.ok) continue;
    if (!best) {
      best = r.index;
      continue;
    }
    const EvaluationRecord& b = history_[static_cast<std::size_t>(*best)];
    if (r.within_tolerance != b.within_tolerance ? r.within_tolerance : r.objective < b.objective) best = r.index;
  }
  return best;
}

std::optional<int> Evaluator::first_within_tolerance() const {
  for (const auto& r : history_)
    if (r.ok && r.within_tolerance) return r.index;
  return std::nullopt;
}

EvaluationRecord Evaluator::replay(const store::ResultsDb::Evaluation& e, const std::vector<double>& x,
                                   const lab::MicroParams& p, const std::string& key) const {
  EvaluationRecord r;
  r.x = x;
  r.params = p;
  r.key = key;
  r.replayed = true;
  r.wall_s = e.wall_s;
  r.objective = e.objective.value_or(0.0);
  if (e.state == "failed") {
    r.ok = false;
    r.error = e.error.value_or("failed");
    return r;
  }
  r.ok = true;
  for (Property prop : kProperties) {
    const int k = static_cast<int>(prop);
    bool found = false;
    for (const auto& m : e.metrics) {
      if (m.name != name(prop)) continue;
      r.mean[k] = m.mean;
      r.scatter[k] = m.scatter;
      r.rel_error[k] = m.rel_error;
      found = true;
    }
    if (!found) throw std::runtime_error("evaluation " + std::to_string(e.evaluation_id) + " is complete but has no '" +
                                         name(prop) + "' metric");
  }
  r.within_tolerance = within_tolerance(r.rel_error, spec_.targets);
  r.per_seed = stored_per_seed(p);
  return r;
}

// The per-seed values of a stored evaluation, from its test runs (empty where one is missing),
// so that a replayed record carries what a computed one does.
std::array<std::vector<double>, kPropertyCount> Evaluator::stored_per_seed(const lab::MicroParams& p) const {
  std::array<std::vector<double>, kPropertyCount> out;
  for (Property prop : kProperties) {
    const PropertySource source = property_source(prop);
    auto& values = out[static_cast<std::size_t>(prop)];
    for (std::uint64_t seed : spec_.seeds.of(source.test)) {
      const auto rows = options_.db->query(
          "SELECT o.value FROM runs r JOIN outcomes o USING(run_id) WHERE r.run_key = ?1 AND r.state = 'complete' AND o.name = ?2",
          {run_key(source.test, p, seed), source.outcome});
      if (rows.rows.empty() || !rows.rows[0][0].is_number()) return {};
      values.push_back(rows.rows[0][0].get<double>());
    }
  }
  return out;
}

// ---- the test runs of a batch, through the run queue -----------------------------------------------

store::RunRequest Evaluator::request_of(const Task& task) const {
  store::RunRequest request;
  request.campaign_id = campaign_id_;
  request.evaluation_id = task.evaluation_id;
  request.run_key = run_key(task.test, *task.params, task.seed);
  request.scene = task.test;
  request.params = lab::to_json(*task.params);
  request.alpha = test_spec(spec_, task.test).at("alpha").get<double>();  // percent
  request.seed = static_cast<std::int64_t>(task.seed);
  request.parameter_set = dem::stable_hash(lab::to_json(*task.params).dump()).substr(0, 8);
  request.parameters_source = "calibration " + spec_.name;
  request.group_key = "evaluation=" + std::to_string(task.pending);
  request.coordinates = {{"evaluation", task.pending}, {"seed", static_cast<double>(task.seed)}};
  request.code = to_json(code_identity());
  return request;
}

void Evaluator::run_pool(std::vector<Task>& tasks) {
  if (tasks.empty()) return;
  int threads = options_.coordinator ? options_.coordinator->slots()
                : options_.threads > 0  ? options_.threads
                                        : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, static_cast<int>(tasks.size()));
  store::ResultsDb* db = options_.db;
  const auto t0 = Clock::now();
  store::QueuePolicy policy;
  policy.stale_after_s = options_.stale_after_s;
  policy.heartbeat_s = options_.heartbeat_s;

  // Each round runs the tasks not settled yet; a task another live worker holds (busy) waits for
  // it, a round later, until it is complete there or abandoned and taken over here.
  std::vector<std::size_t> open(tasks.size());
  for (std::size_t k = 0; k < tasks.size(); ++k) open[k] = k;
  while (!open.empty()) {
    std::vector<store::QueueJob> jobs;
    for (std::size_t k : open) {
      Task& task = tasks[k];
      store::QueueJob job;
      job.request = request_of(task);
      job.run = [this, &task](const store::Claim&) {
        shared_->model_calls.fetch_add(1);
        task.executed = true;
        const auto local = [&] { return run_test(model_, task.test, *task.params, task.seed); };
        if (!options_.coordinator) return local();
        return options_.coordinator->run(test_work(task.test, *task.params, task.seed), local);
      };
      jobs.push_back(std::move(job));
    }
    store::QueueCallbacks callbacks;
    if (db && !lease_owner_.empty()) callbacks.beat = [this, db] { db->renew_lease(campaign_id_, lease_owner_); };
    const std::vector<store::JobReport> reports = store::run_jobs(db, jobs, threads, policy, options_.stop, callbacks);
    if (options_.stop && options_.stop->load())
      throw store::RunInterrupted("calibration interrupted; the finished runs are kept, the same command resumes");
    std::vector<std::size_t> waiting;
    for (std::size_t n = 0; n < open.size(); ++n) {
      Task& task = tasks[open[n]];
      const store::JobReport& r = reports[n];
      task.finished_s = seconds_since(t0);
      switch (r.outcome) {
        case store::JobOutcome::complete:
          task.values = r.result.outcomes;
          task.ok = true;
          break;
        case store::JobOutcome::already_complete: {
          const auto rows = db->query("SELECT name, value FROM outcomes WHERE run_id = ?1", {r.claim.run_id});
          for (const auto& row : rows.rows)
            task.values[row[0].get<std::string>()] =
                row[1].is_number() ? row[1].get<double>() : std::numeric_limits<double>::quiet_NaN();
          task.reused = true;
          if (auto err = check_outcome(task.test, TestOutcome{task.values, {}, 0, 0, 0, 0}))
            task.error = *err;
          else
            task.ok = true;
          break;
        }
        case store::JobOutcome::busy:
        case store::JobOutcome::lost: waiting.push_back(open[n]); break;
        default: task.error = r.error.empty() ? "run failed" : r.error;
      }
    }
    open = waiting;
    if (!open.empty()) std::this_thread::sleep_for(std::chrono::duration<double>(std::max(0.05, options_.heartbeat_s)));
  }
}

// ---- combining the runs of one evaluation --------------------------------------------------------

void Evaluator::finish(Pending& pending, std::vector<Task>& tasks) {
  EvaluationRecord& r = pending.record;
  std::array<std::vector<double>, kPropertyCount> values;
  std::string error;
  double finished = 0;
  for (const Task& t : tasks) {  // tasks are in (evaluation, seed, test) order
    if (t.pending != r.index) continue;
    finished = std::max(finished, t.finished_s);
    r.runs_executed += t.executed ? 1 : 0;
    r.runs_reused += t.reused ? 1 : 0;
    if (!t.ok) {
      if (error.empty())
        error = t.test + " seed " + std::to_string(t.seed) + ": " + t.error;
      continue;
    }
    for (Property p : kProperties)
      if (property_source(p).test == t.test)
        values[static_cast<int>(p)].push_back(t.values.at(property_source(p).outcome));
  }
  r.wall_s = finished;
  if (error.empty()) {
    for (int k = 0; k < kPropertyCount; ++k) {
      if (values[k].size() != spec_.seeds.count(kProperties[static_cast<std::size_t>(k)]))
        error = "internal: missing seed results";
      r.mean[k] = mean(values[k]);
      r.scatter[k] = sample_sd(values[k]);
    }
  }
  if (!error.empty()) {
    std::vector<double> successful;
    for (const auto& h : history_)
      if (h.ok) successful.push_back(h.objective);
    r.ok = false;
    r.error = error;
    r.objective = failure_penalty(successful, spec_.targets);
    if (options_.db) options_.db->fail_evaluation(*pending.evaluation_id, r.error, r.objective);
    return;
  }
  r.per_seed = values;
  r.rel_error = relative_errors(r.mean, spec_.targets);
  r.objective = objective(r.rel_error, spec_.targets);
  r.within_tolerance = within_tolerance(r.rel_error, spec_.targets);
  r.ok = true;
  if (options_.db) {
    std::vector<store::ResultsDb::Metric> metrics;
    for (Property p : kProperties) {
      const int k = static_cast<int>(p);
      metrics.push_back({name(p), r.mean[k], r.scatter[k], spec_.targets[k].value, r.rel_error[k]});
    }
    options_.db->complete_evaluation(*pending.evaluation_id, r.objective, metrics, r.wall_s);
  }
}

// ---- a batch -------------------------------------------------------------------------------------

std::vector<EvaluationRecord> Evaluator::evaluate(const std::vector<std::vector<double>>& xs,
                                                  const std::string& phase) {
  std::vector<EvaluationRecord> out(xs.size());
  std::vector<Pending> pending;
  std::vector<int> appended;  // slots of history entries in order (replayed or pending)
  std::vector<std::pair<std::string, int>> batch_keys;  // key -> slot of this batch

  for (std::size_t slot = 0; slot < xs.size(); ++slot) {
    const lab::MicroParams p = space_.to_params(xs[slot]);
    const std::string key = evaluation_key(p);
    const auto in_session = std::find_if(keys_.begin(), keys_.end(), [&](const auto& k) { return k.first == key; });
    if (in_session != keys_.end()) {
      out[slot] = history_[static_cast<std::size_t>(in_session->second)];
      out[slot].duplicate_of = in_session->second;
      continue;
    }
    const auto in_batch = std::find_if(batch_keys.begin(), batch_keys.end(), [&](const auto& k) { return k.first == key; });
    if (in_batch != batch_keys.end()) {
      out[slot].duplicate_of = -2 - in_batch->second;  // resolved below
      continue;
    }
    batch_keys.emplace_back(key, static_cast<int>(slot));
    const int index = static_cast<int>(history_.size() + appended.size());
    appended.push_back(static_cast<int>(slot));
    if (options_.db) {
      if (auto e = options_.db->find_evaluation(campaign_id_, key)) {
        out[slot] = replay(*e, xs[slot], p, key);
        out[slot].index = index;
        out[slot].phase = phase;
        out[slot].seeds = spec_.seeds;
        continue;
      }
    }
    Pending pe;
    pe.slot = static_cast<int>(slot);
    pe.record.index = index;
    pe.record.phase = phase;
    pe.record.seeds = spec_.seeds;
    pe.record.x = xs[slot];
    pe.record.params = p;
    pe.record.key = key;
    pe.t0 = Clock::now();
    if (options_.db) pe.evaluation_id = options_.db->begin_evaluation(campaign_id_, index, key, lab::to_json(p), xs[slot]);
    pending.push_back(std::move(pe));
  }

  // Every test of every new evaluation in one pool, in (evaluation, seed position, test) order;
  // a test with fewer seeds than another drops out of the later positions.
  std::vector<Task> tasks;
  std::size_t positions = 0;
  for (const std::string& test : calibration_tests()) positions = std::max(positions, spec_.seeds.of(test).size());
  for (std::size_t e = 0; e < pending.size(); ++e)
    for (std::size_t s = 0; s < positions; ++s)
      for (const std::string& test : calibration_tests()) {
        if (s >= spec_.seeds.of(test).size()) continue;
        Task t;
        t.pending = pending[e].record.index;
        t.test = test;
        t.seed = spec_.seeds.of(test)[s];
        t.params = &pending[e].record.params;
        t.evaluation_id = pending[e].evaluation_id;
        tasks.push_back(std::move(t));
      }
  run_pool(tasks);

  // History in order: replayed ones as they are, new ones combined (penalties see the history
  // before them, so the order is fixed).
  std::size_t next_pending = 0;
  for (int slot : appended) {
    EvaluationRecord* r = &out[static_cast<std::size_t>(slot)];
    if (next_pending < pending.size() && pending[next_pending].slot == slot) {
      finish(pending[next_pending], tasks);
      *r = pending[next_pending].record;
      ++next_pending;
    }
    keys_.emplace_back(r->key, r->index);
    history_.push_back(*r);
    if (options_.on_evaluation) options_.on_evaluation(*r);
  }
  for (auto& r : out)
    if (r.duplicate_of <= -2) {
      const int first = -2 - r.duplicate_of;
      r = out[static_cast<std::size_t>(first)];
      r.duplicate_of = r.index;
    }
  return out;
}

// ---- Latin hypercube -------------------------------------------------------------------------------

std::vector<std::vector<double>> latin_hypercube(int n, int dim, std::uint64_t seed) {
  std::vector<std::vector<double>> points(static_cast<std::size_t>(std::max(n, 0)), std::vector<double>(static_cast<std::size_t>(dim)));
  std::uint64_t state = seed * 0x2545f4914f6cdd1dULL + 1;
  for (int d = 0; d < dim; ++d) {
    std::vector<int> strata(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) strata[static_cast<std::size_t>(i)] = i;
    for (int i = n - 1; i > 0; --i) {
      const auto j = static_cast<int>(splitmix64_next(state) % static_cast<std::uint64_t>(i + 1));
      std::swap(strata[static_cast<std::size_t>(i)], strata[static_cast<std::size_t>(j)]);
    }
    for (int i = 0; i < n; ++i)
      points[static_cast<std::size_t>(i)][static_cast<std::size_t>(d)] = (strata[static_cast<std::size_t>(i)] + 0.5) / n;
  }
  return points;
}

}  // namespace dem::calibrate
