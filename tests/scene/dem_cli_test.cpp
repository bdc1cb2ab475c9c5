// The `dem` command line as a process: every bad command line is exit code 2 with a message
// that names what was wrong; --version says which code this is.
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "engine/core/model_version.hpp"
#include "support/temp_dir.hpp"

using Catch::Matchers::Contains;

namespace {

struct Run {
  int code;
  std::string out, err;
};

// Runs dem with `args` in the folder `cwd` ("" = the test's own).
Run dem_cli(const std::string& args, const std::string& cwd = "") {
  const dem::testing::TempDir dir("dem_cli_test");
  const std::string out = dir.file("out.txt"), err = dir.file("err.txt");
  const std::string cmd = (cwd.empty() ? "" : "cd '" + cwd + "' && ") + "'" + std::string(DEM_EXE) + "' " + args +
                          " >'" + out + "' 2>'" + err + "'";
  const int status = std::system(cmd.c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

}  // namespace

TEST_CASE("dem: a mistyped command, a missing file and an unknown flag exit 2 naming them", "[scene][cli]") {
  const Run typo = dem_cli("runn x.json");
  CHECK(typo.code == 2);
  CHECK_THAT(typo.err, Contains("unknown command 'runn'") && Contains("run"));
  const Run missing = dem_cli("run /nonexistent/scene.json");
  CHECK(missing.code == 2);
  CHECK_THAT(missing.err, Contains("/nonexistent/scene.json"));
  const Run flag = dem_cli("lab ucs --dry");
  CHECK(flag.code == 2);
  CHECK_THAT(flag.err, Contains("--dry"));
}

TEST_CASE("dem --version prints the revision and the model version", "[scene][cli]") {
  const Run v = dem_cli("--version");
  CHECK(v.code == 0);
  CHECK_THAT(v.out, Contains("revision") && Contains(std::string("model ") + dem::kModelVersion));
}

TEST_CASE("dem bench without --scene times the shipped 3000-disk scene from any working directory", "[scene][cli]") {
  const dem::testing::TempDir elsewhere("dem_bench_cwd");
  const Run b = dem_cli("bench --steps 5 --warmup 0 --threads 1 --json", elsewhere.path().string());
  REQUIRE(b.code == 0);
  const auto j = nlohmann::json::parse(b.out);
  CHECK(j.at("particles").get<int>() == 3000);
}
