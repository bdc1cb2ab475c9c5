// The bad-input corpus (bad_inputs.json beside this file): every case, run as a process of
// study, calibrate or dem, exits 2 with a message naming the field as the user wrote it, and
// leaves an existing database byte-for-byte as it was.
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support/run_command.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

using dem::testing::slurp;
using Result = dem::testing::CommandResult;

Result run(const std::string& exe, const std::vector<std::string>& args, const fs::path& dir) {
  return dem::testing::run_command(dir, "", exe, args);
}

const std::map<std::string, std::string>& executables() {
  static const std::map<std::string, std::string> e = {
      {"study", DEM_STUDY_EXE}, {"calibrate", DEM_CALIBRATE_EXE}, {"dem", DEM_EXE}};
  return e;
}

}  // namespace

TEST_CASE("every case of the bad-input corpus exits 2, names the field and leaves the database unchanged",
          "[corpus]") {
  const auto corpus = nlohmann::json::parse(slurp(fs::path(DEM_SOURCE_DIR) / "tests/corpus/bad_inputs.json"));
  const auto& cases = corpus.at("cases");
  REQUIRE(cases.size() >= 60);

  // One database and one calibrated.json of a real (fake-model) calibration, copied per case.
  const dem::testing::TempDir base("dem_corpus");
  const std::string spec = (fs::path(DEM_SOURCE_DIR) / "campaigns/targets.json").string();
  fs::copy_file(spec, base.file("spec.json"));
  REQUIRE(run(DEM_CALIBRATE_EXE, {"spec.json", "--model", "fake", "--quiet", "--db", "dem.sqlite", "--output", "cal.json"},
              base.path())
              .code == 0);
  const std::string db_bytes = slurp(base.file("dem.sqlite"));
  REQUIRE(!db_bytes.empty());

  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    const dem::testing::TempDir dir("dem_corpus_case");
    for (const char* f : {"dem.sqlite", "cal.json", "spec.json"}) fs::copy_file(base.file(f), dir.file(f));
    if (c.contains("files"))
      for (const auto& [name, text] : c["files"].items()) std::ofstream(dir.file(name)) << text.get<std::string>();
    std::vector<std::string> args;
    for (const auto& a : c.at("args")) {
      const std::string s = a.get<std::string>();
      args.push_back(s == "DB" ? "dem.sqlite" : s == "CAL" ? "cal.json" : s == "SPEC" ? "spec.json" : s);
    }
    std::string shown = c.at("cmd").get<std::string>();
    for (const auto& a : args) shown += " " + a;
    INFO("case " << i << ": " << shown);
    const Result r = run(executables().at(c.at("cmd").get<std::string>()), args, dir.path());
    INFO(r.text);
    CHECK(r.code == 2);
    for (const auto& m : c.at("message")) CHECK_THAT(r.text, Catch::Matchers::Contains(m.get<std::string>()));
    CHECK(slurp(dir.file("dem.sqlite")) == db_bytes);
    if (c.contains("creates_nothing")) CHECK_FALSE(fs::exists(dir.path() / c["creates_nothing"].get<std::string>()));
  }
}
