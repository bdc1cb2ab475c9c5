#include "store/schema.hpp"

#include <charconv>
#include <set>
#include <vector>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "common/errors.hpp"
#include "common/stable_hash.hpp"

namespace dem::store {

namespace {

// Schema version 1, as first released: a new database is created at version 1 and migrated
// forward, so that every database passes through the same migrations.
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


// The tables of schema version 2 that version 1 did not have, or has with other columns, and
// every view of version 2 (lab_summary is version 5's). Shared by a new database and the migration from version 1.
constexpr std::string_view kRunsV2 = R"sql(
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
  parameter_set TEXT,
  parameters_source TEXT,
  group_key TEXT,
  state TEXT NOT NULL CHECK (state IN ('queued','running','complete','failed','interrupted')),
  attempt INTEGER NOT NULL DEFAULT 0,
  owner TEXT,
  queued_at REAL, started_at REAL, heartbeat_at REAL, finished_at REAL,
  wall_s REAL, host TEXT, pid INTEGER, threads INTEGER, particles INTEGER, steps INTEGER,
  code_json TEXT,
  error TEXT);
)sql";

constexpr std::string_view kAddedV2 = R"sql(
CREATE TABLE run_coordinates (run_id INTEGER NOT NULL REFERENCES runs(run_id) ON DELETE CASCADE,
  name TEXT NOT NULL, value TEXT, number REAL, PRIMARY KEY (run_id, name)) WITHOUT ROWID;

CREATE TABLE campaign_leases (campaign_id INTEGER PRIMARY KEY REFERENCES campaigns(campaign_id),
  owner TEXT NOT NULL, host TEXT, pid INTEGER, acquired_at REAL, heartbeat_at REAL);

CREATE INDEX runs_by_campaign_alpha ON runs (campaign_id, alpha);
CREATE INDEX runs_by_campaign_state ON runs (campaign_id, state);
CREATE INDEX runs_by_scene_state ON runs (scene, state);
CREATE INDEX runs_by_evaluation ON runs (evaluation_id);
CREATE INDEX runs_by_group ON runs (campaign_id, parameter_set, group_key);
)sql";

constexpr std::string_view kViewsV2 = R"sql(
-- One row per complete direct shear run, outcomes pivoted into columns.
CREATE VIEW run_summary AS
SELECT r.run_id, r.campaign_id, c.name AS campaign, r.parameter_set, r.parameters_source, r.group_key,
  r.alpha, r.seed, r.normal_stress, r.scale,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'crack_init_stress') AS crack_init_stress,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'peak_stress') AS peak_stress,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'peak_displacement') AS peak_displacement,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'residual_stress') AS residual_stress,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'failures_total') AS failures_total,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'failures_tensile') AS failures_tensile,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'failures_compressive') AS failures_compressive,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'failures_tst') AS failures_tst,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'failures_cst') AS failures_cst,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'failures_tension_side') AS failures_tension_side,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'failures_compression_side') AS failures_compression_side,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'cst_ratio') AS cst_ratio,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'compression_side_ratio') AS compression_side_ratio,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'bridge_cst_axis_share') AS bridge_cst_axis_share,
  r.wall_s, r.particles
FROM runs r JOIN campaigns c ON c.campaign_id = r.campaign_id
WHERE r.state = 'complete' AND r.scene = 'direct_shear';

-- Per group of direct shear runs (one campaign, one parameter set, every swept coordinate but
-- the seed): the mean and the sample standard deviation over the seeds (two-pass, so large
-- means do not cancel).
CREATE VIEW group_summary AS
WITH d AS (
  SELECT campaign_id, campaign, parameter_set, group_key, alpha, normal_stress, scale,
    crack_init_stress, peak_stress, residual_stress, compression_side_ratio, cst_ratio,
    AVG(crack_init_stress) OVER w AS m_crack, AVG(peak_stress) OVER w AS m_peak,
    AVG(residual_stress) OVER w AS m_residual, AVG(compression_side_ratio) OVER w AS m_side,
    AVG(cst_ratio) OVER w AS m_cst
  FROM run_summary
  WINDOW w AS (PARTITION BY campaign_id, parameter_set, group_key))
SELECT campaign_id, campaign, parameter_set, group_key, MIN(alpha) AS alpha, MIN(normal_stress) AS normal_stress,
  MIN(scale) AS scale, COUNT(*) AS runs,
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
  AVG(compression_side_ratio) AS compression_side_ratio_mean,
  CASE WHEN COUNT(compression_side_ratio) > 1 THEN
    sqrt(SUM((compression_side_ratio - m_side) * (compression_side_ratio - m_side)) / (COUNT(compression_side_ratio) - 1)) END
    AS compression_side_ratio_sd,
  AVG(cst_ratio) AS cst_ratio_mean,
  CASE WHEN COUNT(cst_ratio) > 1 THEN
    sqrt(SUM((cst_ratio - m_cst) * (cst_ratio - m_cst)) / (COUNT(cst_ratio) - 1)) END AS cst_ratio_sd
FROM d
GROUP BY campaign_id, parameter_set, group_key;

-- Every outcome of every test, summarised the same way: one row per (campaign, scene,
-- parameter set, group, outcome) with the number of runs, the mean and the sample standard
-- deviation over the seeds. A new outcome or sweep dimension needs no change here.
CREATE VIEW outcome_summary AS
WITH d AS (
  SELECT r.campaign_id, r.scene, r.parameter_set, r.group_key, o.name, o.value,
    AVG(o.value) OVER (PARTITION BY r.campaign_id, r.scene, r.parameter_set, r.group_key, o.name) AS m
  FROM runs r JOIN outcomes o ON o.run_id = r.run_id WHERE r.state = 'complete')
SELECT campaign_id, scene, parameter_set, group_key, name AS outcome, COUNT(value) AS runs, AVG(value) AS mean,
  CASE WHEN COUNT(value) > 1 THEN sqrt(SUM((value - m) * (value - m)) / (COUNT(value) - 1)) END AS sd
FROM d GROUP BY campaign_id, scene, parameter_set, group_key, name;

-- lab_summary: created by the migration to version 5 (kLabSummaryV5), which every database passes.
)sql";

// Version 1 to 2: the runs table gains its claim owner, parameter set, group key and code
// identity and the state 'interrupted' (SQLite cannot alter a CHECK, so the table is rebuilt,
// with foreign keys off around the transaction); swept coordinates move to run_coordinates
// (filled for version-1 runs from their alpha, seed and normal stress); campaign leases; the
// views are recreated, alpha_summary becoming group_summary.
constexpr std::string_view kMigrateV1toV2 = R"sql(
DROP VIEW run_summary;
DROP VIEW alpha_summary;
DROP VIEW lab_summary;
ALTER TABLE campaigns ADD COLUMN code_json TEXT NOT NULL DEFAULT '{}';
ALTER TABLE evaluations ADD COLUMN code_json TEXT;
ALTER TABLE evaluation_metrics ADD COLUMN se REAL;
ALTER TABLE evaluation_metrics ADD COLUMN n INTEGER;
)sql";

// Into runs_v2 (kRunsV2 under that name), which then replaces runs: renaming the new table, not
// the old one, keeps the REFERENCES runs(run_id) of outcomes, series, events and artifacts.
constexpr std::string_view kCopyRunsV1 = R"sql(
INSERT INTO runs_v2 (run_id, campaign_id, evaluation_id, run_key, scene, params_json, alpha, seed, normal_stress, scale,
  group_key, state, attempt, queued_at, started_at, heartbeat_at, finished_at, wall_s, host, pid, threads, particles,
  steps, error)
SELECT run_id, campaign_id, evaluation_id, run_key, scene, params_json, alpha, seed, normal_stress, scale,
  trim(CASE WHEN alpha IS NULL THEN '' ELSE 'alpha=' || alpha END ||
       CASE WHEN normal_stress IS NULL THEN '' ELSE ' normal_stress=' || normal_stress END),
  state, attempt, queued_at, started_at, heartbeat_at, finished_at, wall_s, host, pid, threads, particles,
  steps, error FROM runs;
DROP TABLE runs;
ALTER TABLE runs_v2 RENAME TO runs;
)sql";

constexpr std::string_view kCoordinatesV1 = R"sql(
INSERT INTO run_coordinates (run_id, name, value, number)
  SELECT run_id, 'alpha', CAST(alpha AS TEXT), alpha FROM runs WHERE alpha IS NOT NULL;
INSERT INTO run_coordinates (run_id, name, value, number)
  SELECT run_id, 'seed', CAST(seed AS TEXT), seed FROM runs WHERE seed IS NOT NULL;
INSERT INTO run_coordinates (run_id, name, value, number)
  SELECT run_id, 'normal_stress', CAST(normal_stress AS TEXT), normal_stress FROM runs WHERE normal_stress IS NOT NULL;
)sql";

// Versions 3 and 4: a convergence knob takes the name of the lab setting it varies ("damping" is
// "local_damping" from version 3, "loading_rate" is "loading_speed" from version 4). Campaign
// names, specs (and their hashes), run parameters, group keys and coordinates are renamed. A run
// key is recomputed with the recipe converge/sweep.cpp's run_key() used when this was written
// (written out here: a migration keeps doing what it did), but only where the stored key is that
// recipe's with the campaign's code version; a run of another code version keeps its key, which
// no current sweep computes.
void rename_knob(sqlite::Connection& c, const std::string& from, const std::string& to) {
  const auto renamed = [&to](nlohmann::json j) {
    j["knob"] = to;
    return j;
  };
  std::vector<std::pair<std::int64_t, std::string>> campaigns;
  {
    sqlite::Statement st = c.prepare(
        "SELECT campaign_id, spec_json FROM campaigns WHERE kind = 'convergence' AND json_valid(spec_json) "
        "AND json_extract(spec_json, '$.knob') = ?1");
    st.bind(1, from);
    while (st.step()) campaigns.emplace_back(st.column_int64(0), st.column_text(1));
  }
  for (const auto& [id, text] : campaigns) {
    const std::string spec = renamed(nlohmann::json::parse(text)).dump();
    sqlite::Statement up = c.prepare(
        "UPDATE campaigns SET spec_json = ?1, spec_hash = ?2, "
        "name = CASE WHEN substr(name, -length(?4) - 1) = ' ' || ?4 THEN substr(name, 1, length(name) - length(?4)) || ?5 ELSE name END "
        "WHERE campaign_id = ?3");
    up.bind(1, spec).bind(2, stable_hash(spec)).bind(3, id).bind(4, from).bind(5, to).run();
  }
  struct Run {
    std::int64_t id;
    std::string key, params, code_version;
  };
  std::vector<Run> runs;
  {
    sqlite::Statement st = c.prepare(
        "SELECT r.run_id, r.run_key, r.params_json, c.code_version FROM runs r JOIN campaigns c USING (campaign_id) "
        "WHERE c.kind = 'convergence' AND json_valid(r.params_json) AND json_extract(r.params_json, '$.knob') = ?1");
    st.bind(1, from);
    while (st.step()) runs.push_back({st.column_int64(0), st.column_text(1), st.column_text(2), st.column_text(3)});
  }
  const auto key_of = [](const nlohmann::json& params, const std::string& code_version) {
    const std::string test = params.at("spec").value("test", std::string());
    return stable_hash("convergence\n" + test + "\n" + params.dump() + "\n" + code_version);
  };
  for (const Run& r : runs) {
    const nlohmann::json old_params = nlohmann::json::parse(r.params);
    const nlohmann::json params = renamed(old_params);
    const bool ours = old_params.contains("spec") && key_of(old_params, r.code_version) == r.key;
    sqlite::Statement up = c.prepare(
        "UPDATE runs SET params_json = ?1, run_key = ?2, "
        "group_key = CASE WHEN substr(group_key, 1, length(?4) + 1) = ?4 || '=' THEN ?5 || substr(group_key, length(?4) + 1) ELSE group_key END "
        "WHERE run_id = ?3");
    up.bind(1, params.dump()).bind(2, ours ? key_of(params, r.code_version) : r.key).bind(3, r.id).bind(4, from).bind(5, to);
    up.run();
    sqlite::Statement co = c.prepare("UPDATE run_coordinates SET name = ?2 WHERE run_id = ?1 AND name = ?3");
    co.bind(1, r.id).bind(2, to).bind(3, from).run();
  }
}

// Version 5: a run's scene is its lab test's name, so the uniaxial test's runs are 'ucs', not
// 'uniaxial'. A study run's key is recomputed with the recipe study/campaign.cpp's run_key() used
// when this was written (the scene, a newline, the parameters as stored), where the stored key is
// that recipe's; convergence keys hold the test's name already, and calibration keys keep their
// token (calibrate/evaluator.cpp), so neither changes. lab_summary then selects the runs by the
// outcomes it shows rather than by a list of scenes.
constexpr std::string_view kLabSummaryV5 = R"sql(
DROP VIEW IF EXISTS lab_summary;
-- One row per complete run that reports any of the Table 2 properties (uniaxial and Brazilian
-- runs of calibrations, studies and convergence studies).
CREATE VIEW lab_summary AS
SELECT r.run_id, r.campaign_id, r.evaluation_id, r.scene, r.parameter_set, r.group_key, r.seed,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'E') AS E,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'nu') AS nu,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'ucs') AS ucs,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'tensile') AS tensile,
  (SELECT value FROM outcomes o WHERE o.run_id = r.run_id AND o.name = 'crack_init_stress') AS crack_init_stress,
  r.wall_s, r.particles
FROM runs r
WHERE r.state = 'complete'
  AND EXISTS (SELECT 1 FROM outcomes o WHERE o.run_id = r.run_id AND o.name IN ('E', 'nu', 'ucs', 'tensile'));
)sql";

void rename_scene(sqlite::Connection& c, const std::string& from, const std::string& to) {
  std::vector<std::pair<std::int64_t, std::string>> keys;
  {
    sqlite::Statement st = c.prepare(
        "SELECT r.run_id, r.run_key, r.params_json FROM runs r JOIN campaigns c USING (campaign_id) "
        "WHERE c.kind = 'sweep' AND r.scene = ?1");
    st.bind(1, from);
    while (st.step())
      if (st.column_text(1) == stable_hash(from + "\n" + st.column_text(2)))
        keys.emplace_back(st.column_int64(0), stable_hash(to + "\n" + st.column_text(2)));
  }
  for (const auto& [id, key] : keys) {
    sqlite::Statement up = c.prepare("UPDATE runs SET run_key = ?2 WHERE run_id = ?1");
    up.bind(1, id).bind(2, key).run();
  }
  sqlite::Statement up = c.prepare("UPDATE runs SET scene = ?2 WHERE scene = ?1");
  up.bind(1, from).bind(2, to).run();
}

// Upgrades a database from schema version `from` to `from + 1`, inside the open transaction.
void migrate(sqlite::Connection& c, int from) {
  switch (from) {
    case 1: {
      c.exec(kMigrateV1toV2);
      std::string runs_v2(kRunsV2);
      runs_v2.replace(runs_v2.find("CREATE TABLE runs ("), 19, "CREATE TABLE runs_v2 (");
      c.exec(runs_v2);
      c.exec(kCopyRunsV1);
      c.exec("DROP INDEX IF EXISTS runs_by_campaign_alpha; DROP INDEX IF EXISTS runs_by_campaign_state; "
             "DROP INDEX IF EXISTS runs_by_scene_state; DROP INDEX IF EXISTS runs_by_evaluation;");
      c.exec(kAddedV2);
      c.exec(kCoordinatesV1);
      c.exec(kViewsV2);
      return;
    }
    case 2: rename_knob(c, "damping", "local_damping"); return;
    case 3: rename_knob(c, "loading_rate", "loading_speed"); return;
    case 4:
      rename_scene(c, "uniaxial", "ucs");
      c.exec(kLabSummaryV5);
      return;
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
  throw InputError("results database " + c.path() + " has schema version " + std::to_string(version) +
                           ", newer than schema version " + std::to_string(kCurrentSchemaVersion) +
                           " supported by this build; use a newer build of the code");
}

[[noreturn]] void refuse_foreign(const sqlite::Connection& c) {
  throw InputError("file " + c.path() + " is an SQLite database but not a results database (no schema_info table)");
}

// The tables a DDL text creates, in the order it creates them.
std::vector<std::string> tables_created(std::string_view ddl) {
  std::vector<std::string> out;
  const std::string_view key = "CREATE TABLE ";
  for (auto at = ddl.find(key); at != std::string_view::npos; at = ddl.find(key, at + key.size())) {
    const auto begin = at + key.size();
    const auto end = ddl.find_first_of(" (", begin);
    out.emplace_back(ddl.substr(begin, end - begin));
  }
  return out;
}

// The tables of a results database at each schema version, from the DDL that makes them.
std::set<std::string> expected_tables(int version) {
  std::set<std::string> t;
  for (auto& name : tables_created(kSchemaV1)) t.insert(std::move(name));
  if (version >= 2)
    for (auto& name : tables_created(kAddedV2)) t.insert(std::move(name));
  return t;
}

std::set<std::string> tables_of(const sqlite::Connection& c) {
  std::set<std::string> t;
  sqlite::Statement st = c.prepare("SELECT name FROM sqlite_schema WHERE type = 'table' AND name NOT LIKE 'sqlite_%'");
  while (st.step()) t.insert(st.column_text(0));
  return t;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// A file with a schema_info table is ours only if it has exactly the tables of its version;
// checked before anything is written to it (not even the journal mode).
void require_own_tables(const sqlite::Connection& c, int version) {
  const std::set<std::string> have = tables_of(c), want = expected_tables(version);
  std::vector<std::string> extra, missing;
  for (const auto& t : have)
    if (!want.count(t)) extra.push_back(t);
  for (const auto& t : want)
    if (!have.count(t)) missing.push_back(t);
  if (extra.empty() && missing.empty()) return;
  throw InputError("file " + c.path() + " has a schema_info table but is not a results database of schema version " +
                   std::to_string(version) + (extra.empty() ? "" : "; tables not of this schema: " + joined(extra)) +
                   (missing.empty() ? "" : "; missing tables: " + joined(missing)) + ". Nothing was changed in it");
}

}  // namespace

std::string_view schema_v1_sql() { return kSchemaV1; }

void require_results_database_or_empty(const sqlite::Connection& connection) {
  if (!table_exists(connection, "schema_info")) {
    if (count_tables(connection) > 0) refuse_foreign(connection);
    return;
  }
  const int version = stored_version(connection);
  if (version > kCurrentSchemaVersion) refuse_newer(connection, version);
  require_own_tables(connection, version);
}

int ensure_schema(sqlite::Connection& connection) {
  // Migrations rebuild tables that others reference: foreign keys are off while they run (the
  // pragma has no effect inside a transaction) and checked after.
  connection.exec("PRAGMA foreign_keys = OFF");
  struct Restore {
    sqlite::Connection& c;
    ~Restore() { c.exec("PRAGMA foreign_keys = ON"); }
  } restore{connection};
  sqlite::Transaction tx(connection);
  int version = 1;
  if (!table_exists(connection, "schema_info")) {
    if (count_tables(connection) > 0) refuse_foreign(connection);
    connection.exec(kSchemaV1);  // a new database: version 1, then the migrations below
  } else {
    version = stored_version(connection);
    if (version > kCurrentSchemaVersion) refuse_newer(connection, version);
  }
  const bool migrated = version < kCurrentSchemaVersion;
  while (version < kCurrentSchemaVersion) {
    migrate(connection, version);
    ++version;
    sqlite::Statement st = connection.prepare("UPDATE schema_info SET value = ?1 WHERE key = 'schema_version'");
    st.bind(1, std::to_string(version));
    st.run();
  }
  if (migrated) {
    sqlite::Statement check = connection.prepare("PRAGMA foreign_key_check");
    if (check.step())
      throw std::runtime_error("results database " + connection.path() + ": a foreign key does not hold after the migration");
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
  require_own_tables(connection, version);
  if (version < kCurrentSchemaVersion)
    throw std::runtime_error("results database " + connection.path() + " has schema version " +
                             std::to_string(version) + " and needs migrating to schema version " +
                             std::to_string(kCurrentSchemaVersion) + "; run `study upgrade --db " + connection.path() +
                             "` once (or any command that writes to it)");
  return version;
}

}  // namespace dem::store
