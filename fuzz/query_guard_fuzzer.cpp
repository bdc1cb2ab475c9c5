// The read-only guard of `study query` (store/results_db.cpp) on arbitrary SQL: it runs the
// statement or refuses it, within its row and time bounds, and the database never changes.
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

#include "common/errors.hpp"
#include "fuzz/fuzz_target.hpp"
#include "store/results_db.hpp"
#include "store/sqlite_handle.hpp"

namespace {

struct Fixture {
  std::string path;
  std::unique_ptr<dem::store::ResultsDb> writer;  // keeps the log open, as during a sweep
  std::unique_ptr<dem::store::ResultsDb> reader;
  Fixture() {
    path = (std::filesystem::temp_directory_path() / ("dem_query_fuzz_" + std::to_string(getpid()) + ".sqlite")).string();
    std::filesystem::remove(path);
    writer = std::make_unique<dem::store::ResultsDb>(path);
    writer->ensure_campaign("sweep", "fuzz", {{"a", 1}}, "v");
    reader = std::make_unique<dem::store::ResultsDb>(path, dem::store::Mode::read_only);
  }
  ~Fixture() {
    reader.reset();
    writer.reset();
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  }
  std::int64_t campaigns() const {
    return writer->query("SELECT COUNT(*) FROM campaigns WHERE name = 'fuzz'").rows.at(0).at(0).get<std::int64_t>();
  }
};

}  // namespace

DEM_FUZZ_TARGET(query_guard) {
  static Fixture f;
  const std::string sql(dem::fuzz::text(data, size));
  try {
    (void)f.reader->query(sql, {}, {1000, 0.5});
  } catch (const dem::InputError&) {
  } catch (const dem::store::sqlite::Error&) {  // SQLite's own refusal (syntax, no such table)
  } catch (const std::runtime_error& e) {        // a statement with parameters but no values
    if (std::string(e.what()).find("parameters but") == std::string::npos) throw;
  }
  if (f.campaigns() != 1) std::abort();  // the guard let a write through
  return 0;
}
