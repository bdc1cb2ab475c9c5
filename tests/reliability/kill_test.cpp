// kill -9 at moments spread over a tiny sweep and a tiny calibration: after each kill the
// database passes SQLite's integrity check, every run it holds as complete carries exactly the
// numbers of an uninterrupted run, and the same command again finishes with results identical
// to the uninterrupted run's. DEM_KILL_MOMENTS sets how many moments (default 3 per job here;
// scripts/kill-test runs 20 of each).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "store/results_db.hpp"
#include "support/child_process.hpp"
#include "support/recorded_numbers.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using dem::testing::recorded_numbers;
using dem::testing::TempDir;
using dem::testing::start_process;
using dem::testing::wait_for_exit;

namespace {

using Clock = std::chrono::steady_clock;

int moments() {
  const char* v = std::getenv("DEM_KILL_MOMENTS");
  return v ? std::max(1, std::atoi(v)) : 3;
}

double run_to_end(const fs::path& dir, const std::string& exe, const std::vector<std::string>& args) {
  const auto t0 = Clock::now();
  REQUIRE(wait_for_exit(start_process(dir, exe, args)) == 0);
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Every line of `part` is in `whole`.
bool subset(const std::vector<std::string>& part, const std::vector<std::string>& whole) {
  const std::set<std::string> all(whole.begin(), whole.end());
  for (const auto& line : part)
    if (!all.count(line)) return false;
  return true;
}

std::string integrity(const fs::path& db) {
  const dem::store::ResultsDb d(db.string(), dem::store::Mode::read_only);
  return d.query("PRAGMA integrity_check").rows.at(0).at(0).get<std::string>();
}

// The kill-and-resume cycle of one job: `args` write to db.sqlite in the current folder.
void kill_and_resume(const std::string& exe, const std::vector<std::string>& args) {
  TempDir reference_dir("dem_kill_ref");
  const double wall = run_to_end(reference_dir.path(), exe, args);
  const auto reference = recorded_numbers(reference_dir.path() / "db.sqlite");
  REQUIRE(reference.size() > 100);
  const int n = moments();
  for (int k = 0; k < n; ++k) {
    // Spread over the job, from its start-up to near its end.
    const double at = wall * (0.05 + 0.9 * (k + 0.5) / n);
    INFO("killed at " << at << " s of " << wall << " s");
    TempDir dir("dem_kill");
    const pid_t pid = start_process(dir.path(), exe, args);
    std::this_thread::sleep_for(std::chrono::duration<double>(at));
    kill(pid, SIGKILL);
    wait_for_exit(pid);
    if (fs::exists(dir.path() / "db.sqlite")) {
      CHECK(integrity(dir.path() / "db.sqlite") == "ok");
      // What the killed job recorded complete is right, to the last digit.
      CHECK(subset(recorded_numbers(dir.path() / "db.sqlite"), reference));
    }
    REQUIRE(wait_for_exit(start_process(dir.path(), exe, args)) == 0);
    CHECK(integrity(dir.path() / "db.sqlite") == "ok");
    CHECK(recorded_numbers(dir.path() / "db.sqlite") == reference);
  }
}

}  // namespace

TEST_CASE("a sweep killed with SIGKILL at any moment loses nothing finished and resumes to the same numbers",
          "[reliability][kill]") {
  kill_and_resume(DEM_STUDY_EXE, {"sweep", "--campaign", DEM_TEST_DATA "/tiny-ucs-campaign.json", "--parameters",
                                  "table1", "--converged", "none", "--quiet", "--jobs", "1", "--db", "db.sqlite"});
}

TEST_CASE("a calibration killed with SIGKILL at any moment resumes to the same evaluations and runs",
          "[reliability][kill]") {
  kill_and_resume(DEM_CALIBRATE_EXE, {DEM_TEST_DATA "/tiny-targets.json", "--quiet", "--converged", "none", "--threads",
                                      "2", "--db", "db.sqlite", "--output", "calibrated.json"});
}
