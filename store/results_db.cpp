#include "store/results_db.hpp"

#include <sqlite3.h>
#include <strings.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <atomic>
#include <cerrno>
#include <csignal>

#include "common/errors.hpp"
#include "common/format.hpp"
#include "store/schema.hpp"
#include "store/sqlite_handle.hpp"

namespace dem::store {

static_assert(ResultsDb::kSchemaVersion == kCurrentSchemaVersion, "one schema version for the API and the DDL");

namespace {

using sqlite::Connection;
using sqlite::Statement;
using sqlite::Transaction;

constexpr int kBusyTimeoutMs = 10'000;

double unix_now() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

std::string host_name() {
  std::array<char, 256> buffer{};
  if (gethostname(buffer.data(), buffer.size() - 1) != 0) return "unknown";
  return buffer.data();
}

std::optional<std::string> non_empty(const std::string& text) {
  if (text.empty()) return std::nullopt;
  return text;
}

double or_nan(const std::optional<double>& v) { return v ? *v : std::numeric_limits<double>::quiet_NaN(); }

void configure(Connection& c) {
  c.set_busy_timeout_ms(kBusyTimeoutMs);
  c.exec("PRAGMA foreign_keys = ON");
}

// ---- query(): what a user's SQL may do --------------------------------------------------------

bool equals_ignore_case(const char* a, const char* b) { return a && b && strcasecmp(a, b) == 0; }

bool pragma_allowed(const char* name, const char* argument) {
  // Pragmas whose argument names a table or index, or limits a check: reading only.
  static constexpr const char* kWithArgument[] = {
      "table_info",  "table_xinfo",      "table_list",        "index_list",      "index_info",
      "index_xinfo", "foreign_key_list", "foreign_key_check", "integrity_check", "quick_check"};
  // Pragmas that only report a value when given no argument.
  static constexpr const char* kWithoutArgument[] = {
      "database_list", "compile_options", "collation_list", "function_list",  "module_list",
      "pragma_list",   "schema_version",  "user_version",   "application_id", "page_count",
      "page_size",     "freelist_count",  "encoding",       "foreign_keys",   "data_version"};
  for (const char* allowed : kWithArgument)
    if (equals_ignore_case(name, allowed)) return true;
  if (argument) return false;
  for (const char* allowed : kWithoutArgument)
    if (equals_ignore_case(name, allowed)) return true;
  return false;
}

int read_only_authorizer(void*, int action, const char* arg1, const char* arg2, const char*, const char*) {
  switch (action) {
    case SQLITE_SELECT:
    case SQLITE_READ:
    case SQLITE_FUNCTION:
    case SQLITE_RECURSIVE: return SQLITE_OK;
    case SQLITE_PRAGMA: return pragma_allowed(arg1, arg2) ? SQLITE_OK : SQLITE_DENY;
    default:  // writes, DDL, ATTACH/DETACH, transactions, savepoints, ANALYZE, REINDEX, ...
      return SQLITE_DENY;
  }
}

constexpr const char* kQueryRule =
    "query() runs a single read-only statement (SELECT, WITH ... SELECT, VALUES, EXPLAIN, or a read-only PRAGMA "
    "such as table_info)";

[[noreturn]] void refuse_query(const std::string& why, const std::string& sql) {
  throw InputError("query refused: " + why + "; " + kQueryRule + "; statement: " + sql);
}

// True when the text holds nothing but whitespace, comments and semicolons.
bool no_further_statement(sqlite3* db, std::string_view rest) {
  while (!rest.empty()) {
    sqlite3_stmt* stmt = nullptr;
    const char* tail = nullptr;
    const int rc = sqlite3_prepare_v2(db, rest.data(), static_cast<int>(rest.size()), &stmt, &tail);
    const bool statement = stmt != nullptr;
    sqlite3_finalize(stmt);
    if (rc != SQLITE_OK || statement) return false;
    const auto used = static_cast<std::size_t>(tail - rest.data());
    if (used == 0) return false;
    rest.remove_prefix(used);
  }
  return true;
}

void bind_query_parameter(Statement& st, int index, const nlohmann::json& value) {
  if (value.is_null()) {
    st.bind_null(index);
  } else if (value.is_boolean()) {
    st.bind(index, value.get<bool>() ? 1 : 0);
  } else if (value.is_number_unsigned()) {
    const auto u = value.get<std::uint64_t>();
    if (u <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      st.bind(index, static_cast<std::int64_t>(u));
    else
      st.bind(index, static_cast<double>(u));
  } else if (value.is_number_integer()) {
    st.bind(index, value.get<std::int64_t>());
  } else if (value.is_number_float()) {
    st.bind(index, value.get<double>());
  } else if (value.is_string()) {
    st.bind(index, value.get_ref<const std::string&>());
  } else {
    throw std::runtime_error("query parameter ?" + std::to_string(index) +
                             " must be a number, a string, a bool or null, not " + value.dump());
  }
}

nlohmann::json cell(const Statement& st, int column) {
  switch (st.column_type(column)) {
    case sqlite::ColumnType::integer: return st.column_int64(column);
    case sqlite::ColumnType::real: return st.column_double(column);
    case sqlite::ColumnType::text: return st.column_text(column);
    case sqlite::ColumnType::blob: {
      static constexpr char kHex[] = "0123456789ABCDEF";
      std::string out = "X'";
      for (const char byte : st.column_blob(column)) {
        const auto b = static_cast<unsigned char>(byte);
        out += kHex[b >> 4];
        out += kHex[b & 0xf];
      }
      return out + "'";
    }
    case sqlite::ColumnType::null: break;
  }
  return nullptr;
}

// ---- validation ---------------------------------------------------------------------------------

void require_campaign(const Connection& c, std::int64_t campaign_id, const char* method) {
  Statement st = c.prepare("SELECT 1 FROM campaigns WHERE campaign_id = ?1");
  st.bind(1, campaign_id);
  if (!st.step())
    throw std::runtime_error(std::string(method) + ": campaign " + std::to_string(campaign_id) + " does not exist in " +
                             c.path());
}

void validate(const RunRequest& r, const char* method) {
  if (r.run_key.empty()) throw std::runtime_error(std::string(method) + ": the run key is empty");
  if (r.scene.empty()) throw std::runtime_error(std::string(method) + ": the scene of run " + r.run_key + " is empty");
}

struct RunRow {
  std::string state;
  int attempt = 0;
  std::optional<double> heartbeat_at, started_at;
};

std::optional<RunRow> read_run(const Connection& c, std::int64_t run_id) {
  Statement st = c.prepare("SELECT state, attempt, heartbeat_at, started_at FROM runs WHERE run_id = ?1");
  st.bind(1, run_id);
  if (!st.step()) return std::nullopt;
  return RunRow{st.column_text(0), static_cast<int>(st.column_int64(1)), st.column_optional_double(2),
                st.column_optional_double(3)};
}

RunRow require_run(const Connection& c, std::int64_t run_id, const char* method) {
  auto row = read_run(c, run_id);
  if (!row)
    throw std::runtime_error(std::string(method) + ": run " + std::to_string(run_id) + " does not exist in " +
                             c.path());
  return *row;
}

std::string require_evaluation_state(const Connection& c, std::int64_t evaluation_id, const char* method) {
  Statement st = c.prepare("SELECT state FROM evaluations WHERE evaluation_id = ?1");
  st.bind(1, evaluation_id);
  if (!st.step())
    throw std::runtime_error(std::string(method) + ": evaluation " + std::to_string(evaluation_id) +
                             " does not exist in " + c.path());
  return st.column_text(0);
}

// True when the process that holds a run lives on this host and is gone.
bool owner_gone(const std::optional<std::string>& host, const std::optional<std::int64_t>& pid, const std::string& me) {
  if (!host || !pid || *host != me) return false;
  if (*pid == static_cast<std::int64_t>(getpid())) return false;
  return kill(static_cast<pid_t>(*pid), 0) != 0 && errno == ESRCH;
}

void write_coordinates(Connection& c, std::int64_t run_id, const RunRequest& r) {
  Statement del = c.prepare("DELETE FROM run_coordinates WHERE run_id = ?1");
  del.bind(1, run_id);
  del.run();
  Statement ins = c.prepare("INSERT INTO run_coordinates (run_id, name, value, number) VALUES (?1, ?2, ?3, ?4)");
  for (const auto& [name, v] : r.coordinates) {
    ins.bind(1, run_id).bind(2, name).bind(3, v.is_string() ? v.get<std::string>() : v.dump());
    ins.bind(4, v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt);
    ins.run();
    ins.reset();
  }
}

void bind_request(Statement& st, const RunRequest& r) {
  // ?1 campaign_id, ?2 evaluation_id, ?3 run_key, ?4 scene, ?5 params_json, ?6 alpha, ?7 seed,
  // ?8 normal_stress, ?9 scale, ?13 parameter_set, ?14 parameters_source, ?15 group_key, ?16 code_json
  st.bind(13, non_empty(r.parameter_set));
  st.bind(14, non_empty(r.parameters_source));
  st.bind(15, non_empty(r.group_key));
  st.bind(16, r.code.dump());
  st.bind(1, r.campaign_id);
  st.bind(2, r.evaluation_id);
  st.bind(3, r.run_key);
  st.bind(4, r.scene);
  st.bind(5, r.params.dump());
  st.bind(6, r.alpha);
  st.bind(7, r.seed);
  st.bind(8, r.normal_stress);
  st.bind(9, non_empty(r.scale));
}

constexpr const char* kEvaluationColumns =
    "evaluation_id, idx, eval_key, state, params_json, x_json, objective, error, wall_s";

ResultsDb::Evaluation read_evaluation(const Statement& st) {
  ResultsDb::Evaluation e;
  e.evaluation_id = st.column_int64(0);
  e.idx = static_cast<int>(st.column_int64(1));
  e.eval_key = st.column_text(2);
  e.state = st.column_text(3);
  e.params = nlohmann::json::parse(st.column_text(4));
  e.x = nlohmann::json::parse(st.column_text(5));
  e.objective = st.column_optional_double(6);
  e.error = st.column_optional_text(7);
  e.wall_s = st.column_optional_double(8).value_or(0.0);
  return e;
}

ResultsDb::Metric read_metric(const Statement& st, int first) {
  return ResultsDb::Metric{st.column_text(first), or_nan(st.column_optional_double(first + 1)),
                           or_nan(st.column_optional_double(first + 2)), or_nan(st.column_optional_double(first + 3)),
                           or_nan(st.column_optional_double(first + 4))};
}

std::vector<ResultsDb::Metric> read_metrics(const Connection& c, std::int64_t evaluation_id) {
  Statement st = c.prepare(
      "SELECT name, mean, scatter, target, rel_error FROM evaluation_metrics WHERE evaluation_id = ?1 ORDER BY name");
  st.bind(1, evaluation_id);
  std::vector<ResultsDb::Metric> out;
  while (st.step()) out.push_back(read_metric(st, 0));
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

struct ResultsDb::Impl {
  Impl(const std::string& path, Mode m)
      : mode(m), db(path, m == Mode::read_only ? sqlite::OpenMode::read_only : sqlite::OpenMode::read_write_create) {
    configure(db);
    if (mode == Mode::read_write) {
      require_results_database_or_empty(db);
      const auto journal = db.query_text("PRAGMA journal_mode = WAL");
      if (!journal || !equals_ignore_case(journal->c_str(), "wal"))
        throw std::runtime_error("results database " + path + " cannot use WAL journal mode (got '" +
                                 journal.value_or("?") + "'); put it on a local file system");
      db.exec("PRAGMA synchronous = NORMAL");
      schema_version = ensure_schema(db);
    } else {
      schema_version = check_schema(db);
    }
  }

  // The connection for users' SQL: opened read-only on first use, under the read-only authorizer.
  Connection& query_connection() {
    if (!query_db) {
      query_db.emplace(db.path(), sqlite::OpenMode::read_only);
      configure(*query_db);
      sqlite3_set_authorizer(query_db->raw(), read_only_authorizer, nullptr);
    }
    return *query_db;
  }

  Mode mode;
  Connection db;
  std::optional<Connection> query_db;
  int schema_version = 0;
  std::string host = host_name();
  std::mutex mutex;
};

ResultsDb::ResultsDb(const std::string& path, Mode mode) : path_(path) {
  namespace fs = std::filesystem;
  if (path.empty()) throw std::runtime_error("results database path is empty");
  if (path == ":memory:" || path.rfind("file:", 0) == 0)
    throw std::runtime_error("results database path must name a file, not '" + path + "'");
  std::error_code ec;
  if (mode == Mode::read_only) {
    if (!fs::exists(path, ec))
      throw std::runtime_error("results database " + path + " does not exist (opened read-only)");
    if (fs::is_directory(path, ec))
      throw std::runtime_error("results database " + path + " is a directory, not a database file");
  } else {
    const fs::path parent = fs::path(path).parent_path();
    if (!parent.empty() && !fs::exists(parent, ec)) {
      fs::create_directories(parent, ec);
      if (ec)
        throw std::runtime_error("cannot create the directory " + parent.string() + " of results database " + path +
                                 ": " + ec.message());
    }
  }
  impl_ = std::make_unique<Impl>(path, mode);
}

ResultsDb::~ResultsDb() = default;
ResultsDb::ResultsDb(ResultsDb&&) noexcept = default;
ResultsDb& ResultsDb::operator=(ResultsDb&&) noexcept = default;

ResultsDb::Impl& ResultsDb::impl() const {
  if (!impl_) throw std::logic_error("ResultsDb used after it was moved from");
  return *impl_;
}

ResultsDb::Impl& ResultsDb::writable(const char* method) const {
  Impl& i = impl();
  if (i.mode == Mode::read_only)
    throw std::runtime_error("results database " + path_ + " is open read-only; " + method + " needs Mode::read_write");
  return i;
}

int ResultsDb::schema_version() const { return impl().schema_version; }

const std::string& ResultsDb::path() const { return path_; }

Mode ResultsDb::mode() const { return impl().mode; }

// ---- campaigns ------------------------------------------------------------------------------------

std::int64_t ResultsDb::ensure_campaign(const std::string& kind, const std::string& name, const nlohmann::json& spec,
                                        const std::string& code_version, const nlohmann::json& code) {
  Impl& i = writable("ensure_campaign");
  if (kind != "sweep" && kind != "calibration" && kind != "convergence")
    throw std::runtime_error("ensure_campaign: kind '" + kind + "' is not one of sweep, calibration, convergence");
  if (name.empty()) throw std::runtime_error("ensure_campaign: the campaign name is empty");
  const std::string spec_json = spec.dump();
  const std::string spec_hash = stable_hash(spec_json);

  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  Statement insert = i.db.prepare(
      "INSERT INTO campaigns (kind, name, spec_json, spec_hash, code_version, created_at, code_json) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7) ON CONFLICT (kind, name, spec_hash) DO NOTHING");
  insert.bind(1, kind).bind(2, name).bind(3, spec_json).bind(4, spec_hash).bind(5, code_version).bind(6, unix_now());
  insert.bind(7, code.dump());
  insert.run();
  Statement select =
      i.db.prepare("SELECT campaign_id, spec_json FROM campaigns WHERE kind = ?1 AND name = ?2 AND spec_hash = ?3");
  select.bind(1, kind).bind(2, name).bind(3, spec_hash);
  if (!select.step()) throw std::runtime_error("ensure_campaign: campaign '" + name + "' vanished after insert");
  if (select.column_text(1) != spec_json)
    throw std::runtime_error("ensure_campaign: spec hash collision for campaign '" + name + "' (hash " + spec_hash +
                             ")");
  const std::int64_t id = select.column_int64(0);
  tx.commit();
  return id;
}

// ---- runs -------------------------------------------------------------------------------------------

std::int64_t ResultsDb::enqueue_run(const RunRequest& request) {
  Impl& i = writable("enqueue_run");
  validate(request, "enqueue_run");
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  require_campaign(i.db, request.campaign_id, "enqueue_run");
  Statement insert = i.db.prepare(
      "INSERT INTO runs (campaign_id, evaluation_id, run_key, scene, params_json, alpha, seed, normal_stress, scale, "
      "parameter_set, parameters_source, group_key, code_json, state, attempt, queued_at) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?13, ?14, ?15, ?16, 'queued', 0, ?10) "
      "ON CONFLICT (run_key) DO NOTHING");
  bind_request(insert, request);
  insert.bind(10, unix_now());
  insert.run();
  const bool inserted = i.db.changes() > 0;
  Statement select = i.db.prepare("SELECT run_id FROM runs WHERE run_key = ?1");
  select.bind(1, request.run_key);
  select.step();
  const std::int64_t id = select.column_int64(0);
  if (inserted) write_coordinates(i.db, id, request);
  tx.commit();
  return id;
}

std::string ResultsDb::new_owner_token() {
  Impl& i = impl();
  static std::atomic<std::uint64_t> counter{0};
  return i.host + ":" + std::to_string(getpid()) + ":" + std::to_string(++counter);
}

Claim ResultsDb::claim_run(const RunRequest& request, double stale_after_s) {
  Impl& i = writable("claim_run");
  validate(request, "claim_run");
  const std::string owner = new_owner_token();
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  const double now = unix_now();
  const auto pid = static_cast<std::int64_t>(getpid());

  Statement select = i.db.prepare("SELECT run_id, state, attempt, heartbeat_at, host, pid FROM runs WHERE run_key = ?1");
  select.bind(1, request.run_key);
  const bool known = select.step();
  if (!known) {
    select.reset();
    require_campaign(i.db, request.campaign_id, "claim_run");
    Statement insert = i.db.prepare(
        "INSERT INTO runs (campaign_id, evaluation_id, run_key, scene, params_json, alpha, seed, normal_stress, "
        "scale, parameter_set, parameters_source, group_key, code_json, state, attempt, owner, queued_at, started_at, "
        "heartbeat_at, host, pid) "
        "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?13, ?14, ?15, ?16, 'running', 1, ?17, ?10, ?10, ?10, ?11, ?12)");
    bind_request(insert, request);
    insert.bind(10, now).bind(11, i.host).bind(12, pid).bind(17, owner);
    insert.run();
    const Claim claim{ClaimStatus::claimed, i.db.last_insert_rowid(), 1, owner};
    write_coordinates(i.db, claim.run_id, request);
    tx.commit();
    return claim;
  }
  const std::int64_t run_id = select.column_int64(0);
  const std::string state = select.column_text(1);
  const int attempt = static_cast<int>(select.column_int64(2));
  const std::optional<double> heartbeat_at = select.column_optional_double(3);
  const std::optional<std::string> host = select.column_optional_text(4);
  const std::optional<std::int64_t> holder_pid = select.column_optional_int64(5);

  if (state == "complete") return Claim{ClaimStatus::already_complete, run_id, attempt, ""};
  if (state == "running" && heartbeat_at && now - *heartbeat_at < stale_after_s && !owner_gone(host, holder_pid, i.host))
    return Claim{ClaimStatus::busy, run_id, attempt, ""};

  // queued, failed, interrupted, or running but abandoned (stale, or its process is gone): take it over.
  Statement update = i.db.prepare(
      "UPDATE runs SET state = 'running', attempt = attempt + 1, owner = ?5, started_at = ?2, heartbeat_at = ?2, "
      "finished_at = NULL, wall_s = NULL, host = ?3, pid = ?4, code_json = ?6, error = NULL WHERE run_id = ?1");
  update.bind(1, run_id).bind(2, now).bind(3, i.host).bind(4, pid).bind(5, owner).bind(6, request.code.dump());
  update.run();
  tx.commit();
  return Claim{ClaimStatus::claimed, run_id, attempt + 1, owner};
}

namespace {
// True while the claim holds its run: running, and its owner.
bool holds(const Connection& c, const Claim& claim) {
  Statement st = c.prepare("SELECT 1 FROM runs WHERE run_id = ?1 AND state = 'running' AND owner = ?2");
  st.bind(1, claim.run_id).bind(2, claim.owner);
  return st.step();
}
}  // namespace

bool ResultsDb::heartbeat(const Claim& claim) {
  Impl& i = writable("heartbeat");
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  require_run(i.db, claim.run_id, "heartbeat");
  Statement update =
      i.db.prepare("UPDATE runs SET heartbeat_at = ?2 WHERE run_id = ?1 AND state = 'running' AND owner = ?3");
  update.bind(1, claim.run_id).bind(2, unix_now()).bind(3, claim.owner);
  update.run();
  const bool held = i.db.changes() > 0;
  tx.commit();
  return held;
}

bool ResultsDb::complete_run(const Claim& claim, const RunResult& result) {
  Impl& i = writable("complete_run");
  const std::int64_t run_id = claim.run_id;
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  require_run(i.db, run_id, "complete_run");
  if (!holds(i.db, claim)) return false;  // taken over: the other owner records it

  // Which row is being written, for the error message.
  const char* part = "old rows";
  std::size_t item = 0;
  try {
    for (const char* table : {"outcomes", "series", "events", "artifacts"}) {
      Statement del = i.db.prepare(std::string("DELETE FROM ") + table + " WHERE run_id = ?1");
      del.bind(1, run_id);
      del.run();
    }

    part = "outcome";
    Statement outcome = i.db.prepare("INSERT INTO outcomes (run_id, name, value) VALUES (?1, ?2, ?3)");
    for (const auto& [name, value] : result.outcomes) {
      outcome.bind(1, run_id).bind(2, name).bind(3, value);
      outcome.run();
      outcome.reset();
      ++item;
    }

    part = "series";
    item = 0;
    Statement point = i.db.prepare("INSERT INTO series (run_id, name, idx, x, y) VALUES (?1, ?2, ?3, ?4, ?5)");
    for (const SeriesData& s : result.series) {
      if (s.x.size() != s.y.size())
        throw std::runtime_error("series '" + s.name + "' has " + std::to_string(s.x.size()) + " x values but " +
                                 std::to_string(s.y.size()) + " y values");
      for (std::size_t k = 0; k < s.x.size(); ++k) {
        point.bind(1, run_id).bind(2, s.name).bind(3, static_cast<std::int64_t>(k)).bind(4, s.x[k]).bind(5, s.y[k]);
        point.run();
        point.reset();
      }
      ++item;
    }

    part = "event";
    item = 0;
    Statement event = i.db.prepare(
        "INSERT INTO events (run_id, idx, step, time, displacement, x, y, particle_i, particle_j, type, f, fn, fs, m) "
        "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)");
    for (const EventRow& e : result.events) {
      event.bind(1, run_id).bind(2, static_cast<std::int64_t>(item)).bind(3, e.step).bind(4, e.time);
      event.bind(5, e.displacement).bind(6, e.x).bind(7, e.y).bind(8, e.particle_i).bind(9, e.particle_j);
      event.bind(10, non_empty(e.type)).bind(11, e.f).bind(12, e.fn).bind(13, e.fs).bind(14, e.m);
      event.run();
      event.reset();
      ++item;
    }

    part = "artifact";
    item = 0;
    Statement artifact = i.db.prepare("INSERT INTO artifacts (run_id, label, kind, path) VALUES (?1, ?2, ?3, ?4)");
    for (const ArtifactRow& a : result.artifacts) {
      artifact.bind(1, run_id).bind(2, a.label).bind(3, a.kind).bind(4, a.path);
      artifact.run();
      artifact.reset();
      ++item;
    }

    part = "run state";
    item = 0;
    Statement update = i.db.prepare(
        "UPDATE runs SET state = 'complete', finished_at = ?2, heartbeat_at = ?2, wall_s = ?3, threads = ?4, "
        "particles = ?5, steps = ?6, error = NULL WHERE run_id = ?1");
    update.bind(1, run_id).bind(2, unix_now()).bind(3, result.wall_s).bind(4, result.threads);
    update.bind(5, result.particles).bind(6, result.steps);
    update.run();
    tx.commit();
  } catch (const std::exception& e) {
    throw std::runtime_error("complete_run: run " + std::to_string(run_id) + " not completed (nothing written), " +
                             part + " " + std::to_string(item) + ": " + e.what());
  }
  return true;
}

namespace {
bool finish_unsuccessfully(Connection& c, const Claim& claim, const char* state, const std::string& error) {
  if (!holds(c, claim)) return false;
  Statement read = c.prepare("SELECT started_at FROM runs WHERE run_id = ?1");
  read.bind(1, claim.run_id);
  read.step();
  const std::optional<double> started = read.column_optional_double(0);
  const double now = unix_now();
  Statement update = c.prepare(
      "UPDATE runs SET state = ?5, error = ?2, finished_at = ?3, wall_s = ?4, heartbeat_at = NULL WHERE run_id = ?1");
  update.bind(1, claim.run_id).bind(2, error).bind(3, now).bind(5, std::string(state));
  update.bind(4, started ? std::optional<double>(now - *started) : std::nullopt);
  update.run();
  return true;
}
}  // namespace

bool ResultsDb::fail_run(const Claim& claim, const std::string& error) {
  Impl& i = writable("fail_run");
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  require_run(i.db, claim.run_id, "fail_run");
  const bool done = finish_unsuccessfully(i.db, claim, "failed", error);
  tx.commit();
  return done;
}

bool ResultsDb::interrupt_run(const Claim& claim, const std::string& why) {
  Impl& i = writable("interrupt_run");
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  require_run(i.db, claim.run_id, "interrupt_run");
  const bool done = finish_unsuccessfully(i.db, claim, "interrupted", why);
  tx.commit();
  return done;
}

// ---- campaign leases ----------------------------------------------------------------------------

Lease ResultsDb::acquire_lease(std::int64_t campaign_id, const std::string& owner, double stale_after_s) {
  Impl& i = writable("acquire_lease");
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  require_campaign(i.db, campaign_id, "acquire_lease");
  const double now = unix_now();
  Statement read = i.db.prepare("SELECT owner, host, pid, heartbeat_at FROM campaign_leases WHERE campaign_id = ?1");
  read.bind(1, campaign_id);
  if (read.step()) {
    Lease held;
    held.owner = read.column_text(0);
    held.host = read.column_optional_text(1).value_or("");
    held.pid = read.column_optional_int64(2).value_or(0);
    const double beat = read.column_optional_double(3).value_or(0.0);
    held.heartbeat_age_s = now - beat;
    const bool mine = held.owner == owner;
    if (!mine && held.heartbeat_age_s < stale_after_s && !owner_gone(held.host, held.pid, i.host)) return held;
  }
  Statement upsert = i.db.prepare(
      "INSERT INTO campaign_leases (campaign_id, owner, host, pid, acquired_at, heartbeat_at) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?5) ON CONFLICT (campaign_id) DO UPDATE SET owner = excluded.owner, "
      "host = excluded.host, pid = excluded.pid, acquired_at = excluded.acquired_at, heartbeat_at = excluded.heartbeat_at");
  upsert.bind(1, campaign_id).bind(2, owner).bind(3, i.host).bind(4, static_cast<std::int64_t>(getpid())).bind(5, now);
  upsert.run();
  tx.commit();
  Lease mine;
  mine.acquired = true;
  mine.owner = owner;
  mine.host = i.host;
  mine.pid = static_cast<std::int64_t>(getpid());
  return mine;
}

void ResultsDb::renew_lease(std::int64_t campaign_id, const std::string& owner) {
  Impl& i = writable("renew_lease");
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  Statement update = i.db.prepare("UPDATE campaign_leases SET heartbeat_at = ?3 WHERE campaign_id = ?1 AND owner = ?2");
  update.bind(1, campaign_id).bind(2, owner).bind(3, unix_now());
  update.run();
  tx.commit();
}

void ResultsDb::release_lease(std::int64_t campaign_id, const std::string& owner) {
  Impl& i = writable("release_lease");
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  Statement del = i.db.prepare("DELETE FROM campaign_leases WHERE campaign_id = ?1 AND owner = ?2");
  del.bind(1, campaign_id).bind(2, owner);
  del.run();
  tx.commit();
}

std::optional<std::string> ResultsDb::run_state(const std::string& run_key) const {
  Impl& i = impl();
  std::lock_guard lock(i.mutex);
  Statement st = i.db.prepare("SELECT state FROM runs WHERE run_key = ?1");
  st.bind(1, run_key);
  if (!st.step()) return std::nullopt;
  return st.column_text(0);
}

// ---- evaluations ------------------------------------------------------------------------------------

std::int64_t ResultsDb::begin_evaluation(std::int64_t campaign_id, int idx, const std::string& eval_key,
                                         const nlohmann::json& params, const nlohmann::json& x) {
  Impl& i = writable("begin_evaluation");
  if (idx < 0) throw std::runtime_error("begin_evaluation: idx " + std::to_string(idx) + " is negative");
  if (eval_key.empty()) throw std::runtime_error("begin_evaluation: the evaluation key is empty");
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  require_campaign(i.db, campaign_id, "begin_evaluation");
  Statement upsert = i.db.prepare(
      "INSERT INTO evaluations (campaign_id, idx, eval_key, params_json, x_json, state, started_at) "
      "VALUES (?1, ?2, ?3, ?4, ?5, 'running', ?6) "
      "ON CONFLICT (campaign_id, idx) DO UPDATE SET eval_key = excluded.eval_key, "
      "params_json = excluded.params_json, x_json = excluded.x_json, state = 'running', objective = NULL, "
      "error = NULL, started_at = excluded.started_at, finished_at = NULL, wall_s = NULL");
  upsert.bind(1, campaign_id).bind(2, idx).bind(3, eval_key).bind(4, params.dump()).bind(5, x.dump());
  upsert.bind(6, unix_now());
  upsert.run();
  Statement select = i.db.prepare("SELECT evaluation_id FROM evaluations WHERE campaign_id = ?1 AND idx = ?2");
  select.bind(1, campaign_id).bind(2, idx);
  select.step();
  const std::int64_t id = select.column_int64(0);
  Statement clear = i.db.prepare("DELETE FROM evaluation_metrics WHERE evaluation_id = ?1");
  clear.bind(1, id);
  clear.run();
  tx.commit();
  return id;
}

void ResultsDb::complete_evaluation(std::int64_t evaluation_id, double objective, const std::vector<Metric>& metrics,
                                    double wall_s) {
  Impl& i = writable("complete_evaluation");
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  const std::string state = require_evaluation_state(i.db, evaluation_id, "complete_evaluation");
  if (state != "running")
    throw std::runtime_error("complete_evaluation: evaluation " + std::to_string(evaluation_id) + " is " + state +
                             ", not running; begin it first");
  Statement clear = i.db.prepare("DELETE FROM evaluation_metrics WHERE evaluation_id = ?1");
  clear.bind(1, evaluation_id);
  clear.run();
  Statement insert = i.db.prepare(
      "INSERT INTO evaluation_metrics (evaluation_id, name, mean, scatter, target, rel_error) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  for (const Metric& m : metrics) {
    insert.bind(1, evaluation_id).bind(2, m.name).bind(3, m.mean).bind(4, m.scatter).bind(5, m.target);
    insert.bind(6, m.rel_error);
    insert.run();
    insert.reset();
  }
  Statement update = i.db.prepare(
      "UPDATE evaluations SET state = 'complete', objective = ?2, error = NULL, finished_at = ?3, wall_s = ?4 "
      "WHERE evaluation_id = ?1");
  update.bind(1, evaluation_id).bind(2, objective).bind(3, unix_now()).bind(4, wall_s);
  update.run();
  tx.commit();
}

void ResultsDb::fail_evaluation(std::int64_t evaluation_id, const std::string& error, double penalty_objective) {
  Impl& i = writable("fail_evaluation");
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db);
  const std::string state = require_evaluation_state(i.db, evaluation_id, "fail_evaluation");
  if (state != "running")
    throw std::runtime_error("fail_evaluation: evaluation " + std::to_string(evaluation_id) + " is " + state +
                             ", not running; begin it first");
  Statement update = i.db.prepare(
      "UPDATE evaluations SET state = 'failed', objective = ?2, error = ?3, finished_at = ?4, "
      "wall_s = ?4 - started_at WHERE evaluation_id = ?1");
  update.bind(1, evaluation_id).bind(2, penalty_objective).bind(3, error).bind(4, unix_now());
  update.run();
  tx.commit();
}

std::optional<ResultsDb::Evaluation> ResultsDb::find_evaluation(std::int64_t campaign_id,
                                                                const std::string& eval_key) const {
  Impl& i = impl();
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db, Transaction::Kind::deferred);
  Statement st = i.db.prepare(std::string("SELECT ") + kEvaluationColumns +
                              " FROM evaluations WHERE campaign_id = ?1 AND eval_key = ?2 "
                              "AND state IN ('complete', 'failed') ORDER BY idx DESC LIMIT 1");
  st.bind(1, campaign_id).bind(2, eval_key);
  if (!st.step()) return std::nullopt;
  Evaluation e = read_evaluation(st);
  e.metrics = read_metrics(i.db, e.evaluation_id);
  tx.commit();
  return e;
}

std::vector<ResultsDb::Evaluation> ResultsDb::evaluations(std::int64_t campaign_id) const {
  Impl& i = impl();
  std::lock_guard lock(i.mutex);
  Transaction tx(i.db, Transaction::Kind::deferred);
  Statement st = i.db.prepare(std::string("SELECT ") + kEvaluationColumns +
                              " FROM evaluations WHERE campaign_id = ?1 ORDER BY idx");
  st.bind(1, campaign_id);
  std::vector<Evaluation> out;
  std::map<std::int64_t, std::size_t> position;
  while (st.step()) {
    out.push_back(read_evaluation(st));
    position[out.back().evaluation_id] = out.size() - 1;
  }
  Statement metrics = i.db.prepare(
      "SELECT m.evaluation_id, m.name, m.mean, m.scatter, m.target, m.rel_error FROM evaluation_metrics m "
      "JOIN evaluations e ON e.evaluation_id = m.evaluation_id WHERE e.campaign_id = ?1 "
      "ORDER BY m.evaluation_id, m.name");
  metrics.bind(1, campaign_id);
  while (metrics.step()) out[position.at(metrics.column_int64(0))].metrics.push_back(read_metric(metrics, 1));
  tx.commit();
  return out;
}

// ---- users' SQL ----------------------------------------------------------------------------------------

namespace {

// Stops a statement once its deadline has passed (SQLite then reports SQLITE_INTERRUPT).
int past_deadline(void* deadline) {
  return std::chrono::steady_clock::now() > *static_cast<std::chrono::steady_clock::time_point*>(deadline) ? 1 : 0;
}

}  // namespace

QueryResult ResultsDb::query(const std::string& sql, const std::vector<nlohmann::json>& params,
                             const QueryLimits& limits) const {
  Impl& i = impl();
  std::lock_guard lock(i.mutex);
  Connection& c = i.query_connection();

  std::string_view tail;
  std::optional<Statement> prepared;
  try {
    prepared.emplace(c.prepare(sql, &tail));
  } catch (const sqlite::Error& e) {
    // The authorizer's refusal, reported as SQLITE_AUTH or (e.g. for pragma_* functions) as SQLITE_ERROR.
    if (e.primary_code() == SQLITE_AUTH ||
        std::string_view(e.what()).find("preparing: not authorized") != std::string_view::npos)
      refuse_query(
          "the statement is not read-only (it would write, change a setting, attach a file or open a "
          "transaction)",
          sql);
    if (e.primary_code() == SQLITE_MISUSE) refuse_query("there is no statement", sql);
    throw;
  }
  Statement& st = *prepared;
  if (!no_further_statement(c.raw(), tail)) refuse_query("more than one statement", sql);
  if (!st.read_only()) refuse_query("the statement would change the database", sql);

  if (static_cast<std::size_t>(st.parameter_count()) != params.size())
    throw std::runtime_error("query: the statement has " + std::to_string(st.parameter_count()) + " parameters but " +
                             std::to_string(params.size()) + " values were given; statement: " + sql);
  for (std::size_t k = 0; k < params.size(); ++k) bind_query_parameter(st, static_cast<int>(k + 1), params[k]);

  QueryResult result;
  const int n = st.column_count();
  for (int k = 0; k < n; ++k) result.columns.push_back(st.column_name(k));
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                        std::chrono::duration<double>(limits.max_seconds));
  if (limits.max_seconds > 0) sqlite3_progress_handler(c.raw(), 10000, past_deadline, &deadline);
  struct Unset {
    sqlite3* db;
    ~Unset() { sqlite3_progress_handler(db, 0, nullptr, nullptr); }
  } unset{c.raw()};
  try {
    while (st.step()) {
      if (limits.max_rows > 0 && result.rows.size() == limits.max_rows)
        throw InputError("query stopped: it returns more than " + std::to_string(limits.max_rows) +
                         " rows (--max-rows); add a LIMIT or raise the bound; statement: " + sql);
      std::vector<nlohmann::json> row;
      row.reserve(static_cast<std::size_t>(n));
      for (int k = 0; k < n; ++k) row.push_back(cell(st, k));
      result.rows.push_back(std::move(row));
    }
  } catch (const sqlite::Error& e) {
    if (e.primary_code() == SQLITE_INTERRUPT)
      throw InputError("query stopped: it ran longer than " + format_number(limits.max_seconds) +
                       " s (--max-seconds); narrow it or raise the bound; statement: " + sql);
    throw;
  }
  return result;
}

}  // namespace dem::store
