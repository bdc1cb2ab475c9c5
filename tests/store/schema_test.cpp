// Opening the results database: schema creation, connection settings, version checks and
// clear errors for files that are missing, foreign or too new.
#include <catch2/catch.hpp>

#include <fstream>
#include <set>

#include "store/results_db.hpp"
#include "store/schema.hpp"
#include "store_test_support.hpp"

using Catch::Matchers::Contains;
using dem::store::Mode;
using dem::store::ResultsDb;
using store_test::TempDir;

TEST_CASE("a new database gets schema version 5, WAL journal mode and every table and view of the schema", "[store]") {
  TempDir dir;
  const std::string path = dir.file();
  ResultsDb db(path);
  CHECK(db.schema_version() == 5);
  CHECK(ResultsDb::kSchemaVersion == 5);
  CHECK(db.path() == path);
  CHECK(store_test::raw_text(path, "PRAGMA journal_mode") == "wal");
  CHECK(db.query("SELECT value FROM schema_info WHERE key = 'schema_version'").rows.at(0).at(0) == "5");
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM schema_info WHERE key = 'created_at'") == 1);

  std::set<std::string> names;
  for (const auto& row : db.query("SELECT name FROM sqlite_schema WHERE type IN ('table', 'view')").rows)
    names.insert(row.at(0).get<std::string>());
  const std::set<std::string> expected{"schema_info",     "campaigns",       "campaign_leases", "evaluations",
                                       "evaluation_metrics", "runs",         "run_coordinates", "outcomes",
                                       "series",          "events",          "artifacts",       "run_summary",
                                       "group_summary",   "outcome_summary", "lab_summary"};
  CHECK(names == expected);
}

TEST_CASE("a reopened database keeps its campaigns and runs", "[store]") {
  TempDir dir;
  std::int64_t campaign = 0, run = 0;
  {
    ResultsDb db(dir.file());
    campaign = db.ensure_campaign("sweep", "weathering", {{"alpha", {0, 10}}}, "0.1.0");
    run = db.enqueue_run(store_test::direct_shear_request(campaign, "k1"));
  }
  ResultsDb db(dir.file());
  CHECK(db.run_state("k1") == "queued");
  CHECK(db.ensure_campaign("sweep", "weathering", {{"alpha", {0, 10}}}, "0.1.0") == campaign);
  CHECK(db.enqueue_run(store_test::direct_shear_request(campaign, "k1")) == run);
  ResultsDb reader(dir.file(), Mode::read_only);
  CHECK(reader.schema_version() == 5);
  CHECK(reader.run_state("k1") == "queued");
}

TEST_CASE("a database written by a newer schema version is refused with both versions named", "[store]") {
  TempDir dir;
  const std::string path = dir.file();
  { ResultsDb db(path); }
  store_test::raw_exec(path, "UPDATE schema_info SET value = '6' WHERE key = 'schema_version'");
  REQUIRE_THROWS_WITH(ResultsDb(path), Contains("schema version 6") && Contains("schema version 5"));
  REQUIRE_THROWS_WITH(ResultsDb(path, Mode::read_only), Contains("schema version 6") && Contains("schema version 5"));
  // Refusing does not touch the stored version.
  CHECK(store_test::raw_text(path, "SELECT value FROM schema_info WHERE key = 'schema_version'") == "6");
}

TEST_CASE("opening a missing file read-only fails naming the path and creates nothing", "[store]") {
  TempDir dir;
  const std::string path = dir.file("absent.db");
  REQUIRE_THROWS_WITH(ResultsDb(path, Mode::read_only), Contains(path) && Contains("does not exist"));
  CHECK_FALSE(std::filesystem::exists(path));
}

TEST_CASE("opening read-write creates the missing parent directories of the database", "[store]") {
  TempDir dir;
  const std::string path = (dir.path() / "a" / "b" / "results.db").string();
  ResultsDb db(path);
  CHECK(std::filesystem::exists(path));
  CHECK(db.schema_version() == 5);
}

TEST_CASE("an SQLite file of something else is refused and left as it was", "[store]") {
  TempDir dir;
  const std::string path = dir.file("other.db");
  store_test::raw_exec(path, "CREATE TABLE t (a INTEGER)");
  REQUIRE_THROWS_WITH(ResultsDb(path), Contains("not a results database") && Contains(path));
  CHECK(store_test::raw_text(path, "PRAGMA journal_mode") == "delete");
  CHECK(store_test::raw_text(path, "SELECT COUNT(*) FROM sqlite_schema") == "1");
}

TEST_CASE("a file that is not an SQLite database is refused with SQLite's message and the path", "[store]") {
  TempDir dir;
  const std::string path = dir.file("text.db");
  std::ofstream(path) << "this is not a database, just some text that is long enough to have a header............";
  REQUIRE_THROWS_WITH(ResultsDb(path), Contains("not a database") && Contains(path));
}

TEST_CASE("a run of a campaign that does not exist is refused naming the campaign", "[store]") {
  TempDir dir;
  ResultsDb db(dir.file());
  REQUIRE_THROWS_WITH(db.enqueue_run(store_test::direct_shear_request(42, "k")), Contains("campaign 42"));
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM runs") == 0);
}

TEST_CASE("a moved ResultsDb keeps working in its new owner", "[store]") {
  TempDir dir;
  ResultsDb first(dir.file());
  const auto campaign = first.ensure_campaign("sweep", "s", {{"n", 1}}, "v");
  ResultsDb second = std::move(first);
  CHECK(second.ensure_campaign("sweep", "s", {{"n", 1}}, "v") == campaign);
  CHECK(second.path() == dir.file());
}

TEST_CASE("a version 1 database migrates to the current version keeping every run, outcome and series", "[store]") {
  TempDir dir;
  const std::string path = dir.file("v1.db");
  // A version 1 file as the released code wrote it: one complete direct shear run with an
  // outcome, a series point, an event and an artifact, and one failed run.
  store_test::raw_exec(path, std::string(dem::store::schema_v1_sql()));
  store_test::raw_exec(path,
                       "INSERT INTO campaigns VALUES (1, 'sweep', 'echelon', '{}', 'h', '0.1.0', 1.0);"
                       "INSERT INTO runs (run_id, campaign_id, run_key, scene, params_json, alpha, seed, normal_stress, "
                       "scale, state, attempt) VALUES (1, 1, 'k1', 'direct_shear', '{}', 10, 2, 100000, 'quick', "
                       "'complete', 1), (2, 1, 'k2', 'direct_shear', '{}', 20, 1, 100000, 'quick', 'failed', 1);"
                       "INSERT INTO outcomes VALUES (1, 'peak_stress', 3e5);"
                       "INSERT INTO series VALUES (1, 'shear_stress', 0, 1e-4, 2e5);"
                       "INSERT INTO events (run_id, idx, type) VALUES (1, 0, 'CST');"
                       "INSERT INTO artifacts VALUES (1, 'end.png', 'png', 'fields/end.png');");
  ResultsDb db(path);
  CHECK(db.schema_version() == 5);
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM runs") == 2);
  CHECK(db.run_state("k1") == "complete");
  CHECK(db.run_state("k2") == "failed");
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM outcomes WHERE run_id = 1") == 1);
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM series WHERE run_id = 1") == 1);
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM events WHERE run_id = 1") == 1);
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM artifacts WHERE run_id = 1") == 1);
  // The old columns become coordinates and a group key; the views see the migrated runs.
  CHECK(db.query("SELECT group_key FROM runs WHERE run_id = 1").rows.at(0).at(0) == "alpha=10.0 normal_stress=100000.0");
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM run_coordinates WHERE run_id = 1") == 3);
  CHECK(db.query("SELECT peak_stress FROM run_summary").rows.at(0).at(0) == 3e5);
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM group_summary") == 1);
  // Foreign keys still hold: deleting the run cascades to its rows.
  store_test::raw_exec(path, "PRAGMA foreign_keys = ON; DELETE FROM runs WHERE run_id = 1");
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM outcomes") == 0);
  CHECK(store_test::count(db, "SELECT COUNT(*) FROM run_coordinates WHERE run_id = 1") == 0);
  // The new state is accepted.
  store_test::raw_exec(path, "UPDATE runs SET state = 'interrupted' WHERE run_id = 2");
  CHECK(db.run_state("k2") == "interrupted");
}
