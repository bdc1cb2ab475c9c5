#include "store/schema.hpp"

#include <charconv>
#include <stdexcept>
#include <string>

namespace dem::store {

namespace {

// Schema version 1. Outcome names equal the pivoted column names of the views.
constexpr std::string_view kSchemaV1 = R"sql(
CREATE TABLE schema_info (key TEXT PRIMARY KEY, value TEXT NOT NULL);

CREATE TABLE campaigns (
  campaign_id INTEGER PRIMARY KEY,
  kind TEXT NOT NULL CHECK (kind IN ('sweep','calibration','convergence')),
  name TEXT NOT NULL,
  spec_json TEXT NOT NULL,
  spec_hash TEXT NOT NULL,
  code_version TEXT NOT NULL,
  created_at REAL NOT NULL,
  UNIQUE (kind, name, spec_hash));

CREATE TABLE evaluations (
  evaluation_id INTEGER PRIMARY KEY,
  campaign_id INTEGER NOT NULL REFERENCES campaigns(campaign_id),
  idx INTEGER NOT NULL,
  eval_key TEXT NOT NULL,
  params_json TEXT NOT NULL,
  x_json TEXT NOT NULL,
  state TEXT NOT NULL CHECK (state IN ('running','complete','failed')),
  objective REAL, error TEXT,
  started_at REAL, finished_at REAL, wall_s REAL,
  UNIQUE (campaign_id, idx));

CREATE TABLE evaluation_metrics (
  evaluation_id INTEGER NOT NULL REFERENCES evaluations(evaluation_id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  mean REAL, scatter REAL, target REAL, rel_error REAL,
  PRIMARY KEY (evaluation_id, name));

CREATE TABLE runs (
  run_id INTEGER PRIMARY KEY,
  campaign_id INTEGER NOT NULL REFERENCES campaigns(campaign_id),
  evaluation_id INTEGER REFERENCES evaluations(evaluation_id),
  run_key TEXT NOT NULL UNIQUE,
  scene TEXT NOT NULL,
  params_json TEXT NOT NULL,
  alpha REAL,
  seed INTEGER,
  normal_stress REAL,
  scale TEXT,
  state TEXT NOT NULL CHECK (state IN ('queued','running','complete','failed')),
  attempt INTEGER NOT NULL DEFAULT 0,
  queued_at REAL, started_at REAL, heartbeat_at REAL, finished_at REAL,
  wall_s REAL, host TEXT, pid INTEGER, threads INTEGER, particles INTEGER, steps INTEGER,
  error TEXT);

CREATE TABLE outcomes (run_id INTEGER NOT NULL REFERENCES runs(run_id) ON DELETE CASCADE,
  name TEXT NOT NULL, value REAL, PRIMARY KEY (run_id, name));

CREATE TABLE series (run_id INTEGER NOT NULL REFERENCES runs(run_id) ON DELETE CASCADE,
  name TEXT NOT NULL, idx INTEGER NOT NULL, x REAL, y REAL, PRIMARY KEY (run_id, name, idx)) WITHOUT ROWID;

CREATE TABLE events (run_id INTEGER NOT NULL REFERENCES runs(run_id) ON DELETE CASCADE,
  idx INTEGER NOT NULL, step INTEGER, time REAL, displacement REAL, x REAL, y REAL,
  particle_i INTEGER, particle_j INTEGER,
  type TEXT CHECK (type IN ('tensile','compressive','TST','CST')),
  f REAL, fn REAL, fs REAL, m REAL, PRIMARY KEY (run_id, idx)) WITHOUT ROWID;

CREATE TABLE artifacts (run_id INTEGER NOT NULL REFERENCES runs(run_id) ON DELETE CASCADE,
  label TEXT NOT NULL, kind TEXT NOT NULL, path TEXT NOT NULL, PRIMARY KEY (run_id, label));

CREATE INDEX runs_by_campaign_alpha ON runs (campaign_id, alpha);
CREATE INDEX runs_by_campaign_state ON runs (campaign_id, state);
CREATE INDEX runs_by_scene_state ON runs (scene, state);
CREATE INDEX runs_by_evaluation ON runs (evaluation_id);
CREATE INDEX evaluations_by_key ON evaluations (campaign_id, eval_key);

-- One row per complete direct shear run, outcomes pivoted into columns.
CREATE VIEW run_summary AS
SELECT r.run_id, r.campaign_id, c.name AS campaign, r.alpha, r.seed, r.normal_stress, r.scale,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'crack_init_stress') AS crack_init_stress,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'peak_stress') AS peak_stress,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'peak_displacement') AS peak_displacement,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'residual_stress') AS residual_stress,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'failures_total') AS failures_total,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'failures_tensile') AS failures_tensile,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'failures_compressive') AS failures_compressive,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'failures_tst') AS failures_tst,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'failures_cst') AS failures_cst,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'cst_ratio') AS cst_ratio,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'axis_share') AS axis_share,
  r.wall_s, r.particles
FROM runs r JOIN campaigns c ON c.campaign_id = r.campaign_id
WHERE r.state = 'complete' AND r.scene = 'direct_shear';

-- Mean and sample standard deviation over seeds (two-pass, so large means do not cancel).
CREATE VIEW alpha_summary AS
WITH d AS (
  SELECT campaign_id, campaign, alpha, normal_stress, scale,
    crack_init_stress, peak_stress, residual_stress, cst_ratio,
    AVG(crack_init_stress) OVER w AS m_crack, AVG(peak_stress) OVER w AS m_peak,
    AVG(residual_stress) OVER w AS m_residual, AVG(cst_ratio) OVER w AS m_cst
  FROM run_summary
  WINDOW w AS (PARTITION BY campaign_id, alpha, normal_stress, scale))
SELECT campaign_id, campaign, alpha, normal_stress, scale, COUNT(*) AS runs,
  AVG(crack_init_stress) AS crack_init_stress_mean,
  CASE WHEN COUNT(crack_init_stress) > 1 THEN
    sqrt(SUM((crack_init_stress - m_crack) * (crack_init_stress - m_crack)) / (COUNT(crack_init_stress) - 1)) END
    AS crack_init_stress_sd,
  AVG(peak_stress) AS peak_stress_mean,
  CASE WHEN COUNT(peak_stress) > 1 THEN
    sqrt(SUM((peak_stress - m_peak) * (peak_stress - m_peak)) / (COUNT(peak_stress) - 1)) END AS peak_stress_sd,
  AVG(residual_stress) AS residual_stress_mean,
  CASE WHEN COUNT(residual_stress) > 1 THEN
    sqrt(SUM((residual_stress - m_residual) * (residual_stress - m_residual)) / (COUNT(residual_stress) - 1)) END
    AS residual_stress_sd,
  AVG(cst_ratio) AS cst_ratio_mean,
  CASE WHEN COUNT(cst_ratio) > 1 THEN
    sqrt(SUM((cst_ratio - m_cst) * (cst_ratio - m_cst)) / (COUNT(cst_ratio) - 1)) END AS cst_ratio_sd
FROM d
GROUP BY campaign_id, alpha, normal_stress, scale;

-- One row per complete uniaxial or Brazilian run (virtual lab, calibration).
CREATE VIEW lab_summary AS
SELECT r.run_id, r.campaign_id, r.evaluation_id, r.scene, r.seed,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'E') AS E,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'nu') AS nu,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'ucs') AS ucs,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'tensile') AS tensile,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'crack_init_stress') AS crack_init_stress,
  r.wall_s, r.particles
FROM runs r
WHERE r.state = 'complete' AND r.scene IN ('uniaxial', 'brazilian');

INSERT INTO schema_info (key, value) VALUES ('schema_version', '1');
INSERT INTO schema_info (key, value) VALUES ('created_at', strftime('%Y-%m-%dT%H:%M:%SZ', 'now'));
)sql";

// Upgrades a database from schema version `from` to `from + 1`, inside the open transaction.
// Version 1 is the first: a new version adds a case here with its ALTER/CREATE statements.
void migrate(sqlite::Connection& c, int from) {
  switch (from) {
    default:
      throw std::runtime_error("results database " + c.path() + " has schema version " + std::to_string(from) +
                               " and no migration to schema version " + std::to_string(from + 1) + " is known");
  }
}

bool table_exists(const sqlite::Connection& c, std::string_view name) {
  sqlite::Statement st = c.prepare("SELECT 1 FROM sqlite_schema WHERE type = 'table' AND name = ?1");
  st.bind(1, name);
  return st.step();
}

int count_tables(const sqlite::Connection& c) {
  sqlite::Statement st =
      c.prepare("SELECT COUNT(*) FROM sqlite_schema WHERE type = 'table' AND name NOT LIKE 'sqlite_%'");
  st.step();
  return static_cast<int>(st.column_int64(0));
}

int stored_version(const sqlite::Connection& c) {
  sqlite::Statement st = c.prepare("SELECT value FROM schema_info WHERE key = 'schema_version'");
  if (!st.step())
    throw std::runtime_error("results database " + c.path() + " has a schema_info table without a schema_version");
  const std::string text = st.column_text(0);
  int version = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), version);
  if (ec != std::errc() || end != text.data() + text.size() || version < 1)
    throw std::runtime_error("results database " + c.path() + " has an invalid schema_version '" + text + "'");
  return version;
}

[[noreturn]] void refuse_newer(const sqlite::Connection& c, int version) {
  throw std::runtime_error("results database " + c.path() + " has schema version " + std::to_string(version) +
                           ", newer than schema version " + std::to_string(kCurrentSchemaVersion) +
                           " supported by this build; use a newer build of the code");
}

[[noreturn]] void refuse_foreign(const sqlite::Connection& c) {
  throw std::runtime_error("file " + c.path() +
                           " is an SQLite database but not a results database (no schema_info table)");
}

}  // namespace

std::string_view schema_v1_sql() { return kSchemaV1; }

void require_results_database_or_empty(const sqlite::Connection& connection) {
  if (!table_exists(connection, "schema_info") && count_tables(connection) > 0) refuse_foreign(connection);
}

int ensure_schema(sqlite::Connection& connection) {
  sqlite::Transaction tx(connection);
  int version = 1;
  if (!table_exists(connection, "schema_info")) {
    if (count_tables(connection) > 0) refuse_foreign(connection);
    connection.exec(kSchemaV1);  // a new database: version 1, then the migrations below
  } else {
    version = stored_version(connection);
    if (version > kCurrentSchemaVersion) refuse_newer(connection, version);
  }
  while (version < kCurrentSchemaVersion) {
    migrate(connection, version);
    ++version;
    sqlite::Statement st = connection.prepare("UPDATE schema_info SET value = ?1 WHERE key = 'schema_version'");
    st.bind(1, std::to_string(version));
    st.run();
  }
  tx.commit();
  return version;
}

int check_schema(const sqlite::Connection& connection) {
  if (!table_exists(connection, "schema_info")) {
    if (count_tables(connection) > 0) refuse_foreign(connection);
    throw std::runtime_error("results database " + connection.path() +
                             " is empty (no schema); open it read-write first");
  }
  const int version = stored_version(connection);
  if (version > kCurrentSchemaVersion) refuse_newer(connection, version);
  if (version < kCurrentSchemaVersion)
    throw std::runtime_error("results database " + connection.path() + " has schema version " +
                             std::to_string(version) + " and needs migrating to schema version " +
                             std::to_string(kCurrentSchemaVersion) + "; open it read-write once");
  return version;
}

}  // namespace dem::store
