// The command line: bad input exits 2 naming the field and leaves the database as it was (not
// even created), a dry run writes nothing, the read-only commands never write.
#include <catch2/catch.hpp>

#include <filesystem>

#include "common/code_identity.hpp"
#include "engine/core/model_version.hpp"
#include "store/results_db.hpp"
#include "study_test_support.hpp"

using Catch::Contains;
using study_test::cli;
using study_test::count;
using study_test::FakeShear;
using study_test::TempDir;

namespace fs = std::filesystem;

TEST_CASE("bad sweep input exits 2 naming the field, and creates no database", "[study][cli]") {
  TempDir dir;
  const std::string campaign = study_test::write_campaign(dir);
  const std::string db = dir.file("new/dem.sqlite");
  FakeShear fake;
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"alpha=0,90"}, "alpha = 90"},
      {{"alpha=0,80"}, "alpha_critical = 80 %"},
      {{"bogus=1,2"}, "unknown sweep dimension 'bogus'"},
      {{"void_ratio=0.05"}, "0.17 <= void_ratio <= 1"},
      {{"envelope=round"}, "envelope = 'round'"},
      {{"seed=1,1"}, "given twice"},
      {{"--scale", "huge"}, "unknown scale 'huge'"},
      {{"--parameters", dir.file("nope.json")}, "does not exist"},
      {{"--jobs", "0"}, "jobs"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {"sweep", "--campaign", campaign, "--db", db};
    args.insert(args.end(), c.args.begin(), c.args.end());
    INFO(args.back());
    const auto r = cli(args, fake.backend());
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Contains(c.message));
    CHECK(!fs::exists(db));
    CHECK(!fs::exists(dir.file("new")));
  }
  // A campaign file with an unknown field.
  auto j = study_test::small_campaign_json();
  j["spec"]["joint_angle"] = 30;
  const auto r = cli({"sweep", "--campaign", study_test::write_campaign(dir, j, "bad.json"), "--db", db}, fake.backend());
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Contains("unknown direct_shear field 'joint_angle'"));
  CHECK(!fs::exists(db));
  CHECK(fake.calls() == 0);
  // A campaign file that is missing.
  CHECK(cli({"sweep", "--campaign", dir.file("none.json"), "--db", db}, fake.backend()).code == 2);
  CHECK(!fs::exists(db));
}

TEST_CASE("bad sweep input leaves an existing database unchanged", "[study][cli]") {
  TempDir dir;
  const std::string campaign = study_test::write_campaign(dir);
  const std::string db = dir.file("dem.sqlite");
  FakeShear fake;
  REQUIRE(cli({"sweep", "alpha=0", "seed=1", "--campaign", campaign, "--db", db}, fake.backend()).code == 0);
  REQUIRE(fake.calls() == 1);
  auto counts = [&] {
    dem::store::ResultsDb d(db, dem::store::Mode::read_only);
    return std::vector<std::int64_t>{count(d, "SELECT COUNT(*) FROM campaigns"), count(d, "SELECT COUNT(*) FROM runs"),
                                     count(d, "SELECT COUNT(*) FROM outcomes"), count(d, "SELECT COUNT(*) FROM series"),
                                     count(d, "SELECT COUNT(*) FROM events"),
                                     count(d, "SELECT COUNT(*) FROM runs WHERE state = 'complete'")};
  };
  const auto before = counts();
  CHECK(before[1] == 1);
  const auto r = cli({"sweep", "alpha=5,85", "--campaign", campaign, "--db", db}, fake.backend());
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Contains("alpha = 85"));
  CHECK(counts() == before);
  CHECK(fake.calls() == 1);
}

TEST_CASE("a dry run prints the plan with its run keys and writes nothing", "[study][cli]") {
  TempDir dir;
  const std::string db = dir.file("dem.sqlite");
  const auto r = cli({"sweep", "alpha=0,10", "seed=1,2", "--campaign", study_test::write_campaign(dir), "--db", db,
                      "--dry-run"});
  CHECK(r.code == 0);
  CHECK_THAT(r.out, Contains("4 runs (2 alpha x 2 seed)"));
  CHECK_THAT(r.out, Contains("alpha=10% seed=2"));
  CHECK(!fs::exists(db));
  const auto j = cli({"sweep", "alpha=0,10", "--campaign", study_test::write_campaign(dir), "--db", db, "--dry-run",
                      "--json"});
  const auto plan = nlohmann::json::parse(j.out);
  CHECK(plan.at("runs").size() == 6);
  CHECK(plan.at("runs").at(0).at("run_key").get<std::string>().size() == 16);
}

TEST_CASE("a study built without a runner refuses to sweep before touching the database", "[study][cli]") {
  TempDir dir;
  const std::string db = dir.file("dem.sqlite");
  const auto r = cli({"sweep", "--campaign", study_test::write_campaign(dir), "--db", db});
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Contains("no lab runner"));
  CHECK(!fs::exists(db));
}

TEST_CASE("query commands read only: a missing database is not created, writing SQL is refused", "[study][cli]") {
  TempDir dir;
  const std::string db = dir.file("dem.sqlite");
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"list", "--db", db}, {"summary", "--db", db}, {"show", "1", "--db", db}, {"plot", "--db", db}}) {
    INFO(args[0]);
    const auto r = cli(args);
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Contains("does not exist"));
    CHECK(!fs::exists(db));
  }
  FakeShear fake;
  REQUIRE(cli({"sweep", "alpha=0", "seed=1", "--campaign", study_test::write_campaign(dir), "--db", db},
              fake.backend())
              .code == 0);
  for (const std::string sql : {"DELETE FROM runs", "UPDATE runs SET state = 'queued'", "DROP VIEW run_summary",
                                "SELECT 1; DELETE FROM runs", "PRAGMA journal_mode = DELETE"}) {
    INFO(sql);
    const auto r = cli({"query", sql, "--db", db});
    CHECK(r.code == 2);  // bad input: refused before anything runs
    CHECK_THAT(r.err, Contains("query refused"));
  }
  const auto r = cli({"query", "SELECT state, COUNT(*) AS n FROM runs WHERE alpha = ?1 GROUP BY state", "--arg", "0",
                      "--db", db, "--csv"});
  CHECK(r.code == 0);
  CHECK(r.out == "state,n\ncomplete,1\n");
  CHECK(cli({"show", "99", "--db", db}).code == 2);
  CHECK(cli({"summary", "--campaign", "nope", "--db", db}).code == 2);
  CHECK(cli({"summary", "--csv", "--db", db}).code == 2);  // two tables: --table needed
  CHECK(cli({"export", "1", "--db", db}).code == 2);       // neither --series nor --events
}

TEST_CASE("study fields lists every sweep dimension with its value at the scale and its range", "[study][cli]") {
  TempDir dir;
  const std::string campaign = study_test::write_campaign(dir);
  const auto quick = cli({"fields", "--campaign", campaign});
  CHECK(quick.code == 0);
  CHECK_THAT(quick.out, Contains("scale 'quick'") && Contains("0 < width <= 5 m") && Contains("record_every"));
  CHECK_THAT(quick.out, Contains("0.06 "));
  const auto paper = cli({"fields", "--campaign", campaign, "--scale", "paper"});
  CHECK_THAT(paper.out, Contains("0.219 "));
  CHECK(cli({"fields", "--campaign", campaign, "--scale", "x"}).code == 2);
  CHECK(cli({"nonsense"}).code == 2);
  CHECK(cli({"--help"}).code == 0);
}

TEST_CASE("study --version prints the version, the revision and the model; a mistyped command exits 2",
          "[study][cli]") {
  FakeShear fake;
  const auto v = cli({"--version"}, fake.backend());
  CHECK(v.code == 0);
  CHECK_THAT(v.out, Contains(dem::code_identity().version) && Contains("revision " + dem::code_identity().revision) &&
                        Contains(std::string("model ") + dem::kModelVersion));
  const auto typo = cli({"sweeep"}, fake.backend());
  CHECK(typo.code == 2);
  CHECK_THAT(typo.err, Contains("unknown command 'sweeep'") && Contains("sweep"));
}

TEST_CASE("study sweep --quiet prints no progress lines; without it a run logs its start and end", "[study][cli]") {
  TempDir dir;
  const std::string campaign = study_test::write_campaign(dir);
  FakeShear fake;
  const auto loud = cli({"sweep", "alpha=0", "seed=1", "--campaign", campaign, "--db", dir.file("a.sqlite")}, fake.backend());
  REQUIRE(loud.code == 0);
  CHECK_THAT(loud.err, Contains("[1/1] start") && Contains("[1/1] complete"));
  // 60 progress points, but at most one line per 30 s and quarter of the run: none in a fast run
  CHECK(loud.err.find(" x=") == std::string::npos);
  const auto quiet =
      cli({"sweep", "alpha=0", "seed=1", "--quiet", "--campaign", campaign, "--db", dir.file("b.sqlite")}, fake.backend());
  REQUIRE(quiet.code == 0);
  CHECK(quiet.err.find("[1/1]") == std::string::npos);
}

TEST_CASE("study sweep --progress: plain lines, live status lines rewritten in place, or none, and a bad mode exits 2",
          "[study][cli][progress]") {
  TempDir dir;
  const std::string campaign = study_test::write_campaign(dir);
  FakeShear fake;
  const auto plain = cli({"sweep", "alpha=0", "seed=1", "--progress", "plain", "--campaign", campaign, "--db",
                          dir.file("a.sqlite")},
                         fake.backend());
  REQUIRE(plain.code == 0);
  CHECK_THAT(plain.err, Contains("[1/1] start") && Contains("[1/1] complete") && Contains("1/1 runs done"));
  CHECK(plain.err.find('\033') == std::string::npos);

  const auto live = cli({"sweep", "alpha=0", "seed=1", "--progress", "live", "--campaign", campaign, "--db",
                         dir.file("b.sqlite")},
                        fake.backend());
  REQUIRE(live.code == 0);
  CHECK_THAT(live.err, Contains("worker 1 [1/1]") && Contains("\033[") && Contains("[1/1] complete") &&
                           Contains("1/1 runs done"));
  CHECK(live.err.find("[1/1] start") == std::string::npos);

  const auto none = cli({"sweep", "alpha=0", "seed=1", "--progress", "none", "--campaign", campaign, "--db",
                         dir.file("c.sqlite")},
                        fake.backend());
  REQUIRE(none.code == 0);
  CHECK(none.err.find("[1/1]") == std::string::npos);

  const auto bad = cli({"sweep", "alpha=0", "seed=1", "--progress", "fancy", "--campaign", campaign, "--db",
                        dir.file("d.sqlite")},
                       fake.backend());
  CHECK(bad.code == 2);
  CHECK_THAT(bad.err, Contains("--progress: unknown progress mode 'fancy' (allowed: live, plain, none)"));
  CHECK_FALSE(fs::exists(dir.file("d.sqlite")));
  const auto both = cli({"sweep", "alpha=0", "--quiet", "--progress", "live", "--campaign", campaign, "--db",
                         dir.file("e.sqlite")},
                        fake.backend());
  CHECK(both.code == 2);
  CHECK_THAT(both.err, Contains("--quiet") && Contains("--progress"));
}
