// Files that are not ours are left alone; reading leaves nothing behind; users' queries are bounded.
#include <filesystem>
#include <fstream>
#include <iterator>

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "store_test_support.hpp"

using dem::InputError;
using dem::store::Mode;
using dem::store::ResultsDb;
using Catch::Matchers::Contains;
using store_test::TempDir;

namespace {

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_CASE("a file with a schema_info table but other tables is refused before anything is written to it", "[store]") {
  TempDir dir;
  const std::string path = dir.file("foreign.db");
  store_test::raw_exec(path,
                       "CREATE TABLE schema_info (key TEXT PRIMARY KEY, value TEXT NOT NULL);"
                       "INSERT INTO schema_info VALUES ('schema_version', '2'); CREATE TABLE mine (x)");
  const std::string before = bytes_of(path);
  for (Mode mode : {Mode::read_write, Mode::read_only}) {
    CHECK_THROWS_AS(ResultsDb(path, mode), InputError);
    CHECK_THROWS_WITH(ResultsDb(path, mode), Contains(path) && Contains("tables not of this schema: mine") &&
                                                  Contains("missing tables: artifacts"));
  }
  CHECK(bytes_of(path) == before);  // not even switched to WAL
  CHECK(store_test::raw_text(path, "PRAGMA journal_mode") == "delete");
  CHECK_FALSE(std::filesystem::exists(path + "-wal"));
}

TEST_CASE("a results database with one table more than its schema is refused too", "[store]") {
  TempDir dir;
  const std::string path = dir.file();
  { ResultsDb db(path); }
  store_test::raw_exec(path, "CREATE TABLE notes (text TEXT)");
  CHECK_THROWS_WITH(ResultsDb(path), Contains("tables not of this schema: notes"));
}

TEST_CASE("reading a closed database leaves no -wal or -shm file and sees every committed row", "[store]") {
  TempDir dir;
  const std::string path = dir.file();
  {
    ResultsDb db(path);
    db.ensure_campaign("sweep", "c", {{"a", 1}}, "v");
  }
  REQUIRE_FALSE(std::filesystem::exists(path + "-wal"));
  const std::string before = bytes_of(path);
  {
    const ResultsDb reader(path, Mode::read_only);
    CHECK(store_test::count(reader, "SELECT COUNT(*) FROM campaigns") == 1);
  }
  CHECK_FALSE(std::filesystem::exists(path + "-wal"));
  CHECK_FALSE(std::filesystem::exists(path + "-shm"));
  CHECK(bytes_of(path) == before);
}

TEST_CASE("a reader beside a live writer reads through the write-ahead log", "[store]") {
  TempDir dir;
  const std::string path = dir.file();
  ResultsDb writer(path);
  writer.ensure_campaign("sweep", "first", {{"a", 1}}, "v");
  const ResultsDb reader(path, Mode::read_only);
  writer.ensure_campaign("sweep", "second", {{"a", 2}}, "v");  // in the log, not yet in the file
  CHECK(store_test::count(reader, "SELECT COUNT(*) FROM campaigns") == 2);
}

TEST_CASE("a user's query stops at its row or time bound with an input error saying which", "[store][query]") {
  TempDir dir;
  const std::string path = dir.file();
  { ResultsDb db(path); }
  const ResultsDb db(path, Mode::read_only);
  const std::string endless = "WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c) SELECT x FROM c";
  CHECK_THROWS_WITH(db.query(endless, {}, {1000, 0}), Contains("more than 1000 rows") && Contains("--max-rows"));
  const std::string endless_count =
      "WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c) SELECT COUNT(*) FROM c";
  CHECK_THROWS_AS(db.query(endless_count, {}, {0, 0.2}), InputError);
  CHECK_THROWS_WITH(db.query(endless_count, {}, {0, 0.2}), Contains("longer than 0.2 s"));
  // Within the bounds the rows come back, and a refused statement is an input error.
  CHECK(db.query("WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c WHERE x < 1000) SELECT x FROM c", {},
                 {1000, 10})
            .rows.size() == 1000);
  CHECK_THROWS_AS(db.query("DELETE FROM runs"), InputError);
}
