#pragma once
// The project's results database (one SQLite file, schema in store/schema.cpp), shared by
// `calibrate` and `study`. The database is the record of truth: every write is one
// BEGIN IMMEDIATE transaction, so an interrupted process (even kill -9) leaves either the whole
// write or none of it, and states say what happened (queued, running, complete, failed).
//
// Connection: WAL journal, synchronous NORMAL, foreign keys on, 10 s busy timeout, so several
// processes may share one file (writers wait for each other). One ResultsDb may be used from
// several threads of a process: an internal mutex serialises all access (one writer).
//
// A run's life (store/run_queue.hpp drives it for every tool): queued -> running (claimed by an
// owner token) -> complete, failed or interrupted. Only the owner of a claim may record its
// result; a worker whose claim was taken over (it stalled past the stale time) finds its write
// refused and drops its result.
// Errors are std::runtime_error with SQLite's message, the statement and the database path.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "store/query_format.hpp"
#include "common/stable_hash.hpp"

namespace dem::store {

enum class Mode { read_write, read_only };

// Bounds on a user's query (`study query`); zero: no bound.
struct QueryLimits {
  std::size_t max_rows = 0;
  double max_seconds = 0;
};

// What identifies a run. run_key: hash of scene, parameters, seed and code version (the same
// key in two campaigns is one run, owned by the campaign that first enqueued or claimed it).
struct RunRequest {
  std::int64_t campaign_id = 0;
  std::optional<std::int64_t> evaluation_id;
  std::string run_key, scene;
  nlohmann::json params;
  std::optional<double> alpha, normal_stress;  // alpha in percent (paper Eq. 1), normal stress in Pa
  std::optional<std::int64_t> seed;
  std::string scale;  // empty: stored as NULL
  std::string parameter_set;      // short hash of the micro-parameters (and model options)
  std::string parameters_source;  // where they came from: a file, "Table 1", a calibration
  std::string group_key;          // the swept coordinates but the seed ("alpha=10 friction=0.5")
  std::vector<std::pair<std::string, nlohmann::json>> coordinates;  // every swept value, seed included
  nlohmann::json code = nlohmann::json::object();  // the code identity that runs it
};

struct SeriesData {
  std::string name;
  std::vector<double> x, y;  // same length
};

// One bond or contact failure. type: 'tensile', 'compressive', 'TST' or 'CST' (empty: NULL).
struct EventRow {
  std::int64_t step = 0;
  double time = 0, displacement = 0, x = 0, y = 0;
  std::int32_t particle_i = 0, particle_j = 0;
  std::string type;
  double f = 0, fn = 0, fs = 0, m = 0;
};

struct ArtifactRow {
  std::string label, kind, path;
};

struct RunResult {
  std::map<std::string, double> outcomes;  // NaN is stored as NULL
  std::vector<SeriesData> series;
  std::vector<EventRow> events;
  std::vector<ArtifactRow> artifacts;
  double wall_s = 0;
  std::int64_t particles = 0, steps = 0;
  int threads = 0;
};

enum class ClaimStatus { claimed, already_complete, busy };  // busy: another live worker holds it

struct Claim {
  ClaimStatus status;
  std::int64_t run_id;
  int attempt;        // the attempt now running (claimed), or the stored attempt (already_complete, busy)
  std::string owner;  // claimed: this claim's token ("host:pid:n"); otherwise empty
};

// The holder of a campaign lease: one process runs a calibration campaign at a time.
struct Lease {
  bool acquired = false;
  std::string owner, host;
  std::int64_t pid = 0;
  double heartbeat_age_s = 0;  // of the holder, when not acquired
};

class ResultsDb {
 public:
  static constexpr int kSchemaVersion = 5;

  // read_write: creates the file (and its parent directories) and the schema if missing,
  // migrates an older schema. read_only: the file must exist. Both refuse a newer schema.
  explicit ResultsDb(const std::string& path, Mode mode = Mode::read_write);
  ~ResultsDb();
  ResultsDb(ResultsDb&&) noexcept;
  ResultsDb& operator=(ResultsDb&&) noexcept;
  ResultsDb(const ResultsDb&) = delete;
  ResultsDb& operator=(const ResultsDb&) = delete;

  int schema_version() const;
  const std::string& path() const;
  Mode mode() const;

  // Campaigns: returns the existing id when (kind, name, stable_hash(spec.dump())) exists.
  // kind: 'sweep', 'calibration' or 'convergence'.
  // code_version: what results depend on (the model version and build); code: the full code
  // identity (revision, dirty flag), recorded but not part of the identity.
  std::int64_t ensure_campaign(const std::string& kind, const std::string& name, const nlohmann::json& spec,
                               const std::string& code_version, const nlohmann::json& code = nlohmann::json::object());

  // Runs. enqueue_run inserts a 'queued' run if its key is new (no-op otherwise) and returns its id.
  std::int64_t enqueue_run(const RunRequest& request);
  // claim_run: new key -> insert as running, attempt 1; complete -> already_complete; queued,
  // failed or interrupted, running with heartbeat older than stale_after_s, or running for a
  // process of this host that no longer exists -> running, attempt+1; running for a live
  // worker -> busy. A claim gets a new owner token and sets started_at, heartbeat_at, host, pid,
  // code; clears error.
  Claim claim_run(const RunRequest& request, double stale_after_s);
  // Refreshes heartbeat_at of the claim's run while the claim holds it; false once it does not.
  bool heartbeat(const Claim& claim);
  // One transaction: outcomes, series, events, artifacts replaced, state 'complete', timings.
  // All or nothing. Only while the claim holds the run (state running, its owner): otherwise
  // nothing is written and the result is false (the run was taken over).
  bool complete_run(const Claim& claim, const RunResult& result);
  // State 'failed' (or 'interrupted') with the error text and finished_at, while the claim holds
  // the run; false otherwise. A complete run is never changed.
  bool fail_run(const Claim& claim, const std::string& error);
  bool interrupt_run(const Claim& claim, const std::string& why);
  std::optional<std::string> run_state(const std::string& run_key) const;

  // Campaign leases: acquire succeeds when nobody holds the campaign, when its holder's heartbeat
  // is older than stale_after_s, or when its holder is a process of this host that is gone.
  Lease acquire_lease(std::int64_t campaign_id, const std::string& owner, double stale_after_s);
  void renew_lease(std::int64_t campaign_id, const std::string& owner);
  void release_lease(std::int64_t campaign_id, const std::string& owner);

  // A new owner token "host:pid:n" (unique per process and call).
  std::string new_owner_token();

  // Calibration evaluations (resumable: replay finished ones by eval_key).
  // Upsert by (campaign_id, idx): state running, started_at now; a re-begun index loses its
  // previous objective, error and metrics.
  std::int64_t begin_evaluation(std::int64_t campaign_id, int idx, const std::string& eval_key,
                                const nlohmann::json& params, const nlohmann::json& x);
  struct Metric {
    std::string name;
    double mean, scatter, target, rel_error;
  };
  void complete_evaluation(std::int64_t evaluation_id, double objective, const std::vector<Metric>& metrics,
                           double wall_s);
  // State 'failed', objective = penalty_objective (what the optimiser was told), wall_s from started_at.
  void fail_evaluation(std::int64_t evaluation_id, const std::string& error, double penalty_objective);
  struct Evaluation {
    std::int64_t evaluation_id;
    int idx;
    std::string eval_key, state;
    nlohmann::json params, x;
    std::optional<double> objective;
    std::optional<std::string> error;
    std::vector<Metric> metrics;  // sorted by name
    double wall_s;                // 0 while running
  };
  // The finished (complete or failed) evaluation with this key and the highest idx, if any.
  std::optional<Evaluation> find_evaluation(std::int64_t campaign_id, const std::string& eval_key) const;
  // All evaluations of the campaign, by idx.
  std::vector<Evaluation> evaluations(std::int64_t campaign_id) const;

  // Read-only SQL for users (`study query`), run on a connection opened with SQLITE_OPEN_READONLY
  // under an authorizer that allows reading only. Refuses anything but a single read-only
  // statement (INSERT/UPDATE/DELETE/DROP/ATTACH/PRAGMA writes/transactions/multiple statements)
  // with a clear message. params bind to ?1, ?2, ... (number, string, bool or null).
  // Read-only pragmas such as table_info(runs) and integrity_check are allowed; pragmas that SQLite
  // does not mark read-only (journal_mode, even as a query) and pragma_* table functions are not.
  // limits: a statement returning more rows, or running longer, stops with dem::InputError
  // saying which limit and how to change it (a recursive CTE must not grow until memory is gone).
  QueryResult query(const std::string& sql, const std::vector<nlohmann::json>& params = {},
                    const QueryLimits& limits = {}) const;

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
  Impl& impl() const;
  Impl& writable(const char* method) const;
};

}  // namespace dem::store
