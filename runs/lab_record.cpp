#include "runs/lab_record.hpp"

#include <algorithm>
#include <cctype>
#include <limits>
#include <set>

namespace dem::runs {

std::string event_type(BondFailureType t) { return t == BondFailureType::none ? "" : dem::to_string(t); }

store::RunResult to_run_result(const lab::LabResult& r, int threads, const std::filesystem::path& db_dir) {
  store::RunResult out;
  out.wall_s = r.wall_s;
  out.particles = r.particles;
  out.steps = r.steps;
  out.threads = threads;
  out.outcomes = r.outcomes;
  out.outcomes["wall_s"] = r.wall_s;
  out.outcomes["particles"] = static_cast<double>(r.particles);
  out.outcomes["bonds"] = static_cast<double>(r.bonds);
  out.outcomes["steps"] = static_cast<double>(r.steps);
  for (const lab::Series& s : r.series) out.series.push_back({s.name, s.x, s.y});
  const bool have_x = r.failure_x.size() == r.failures.size();
  out.events.reserve(r.failures.size());
  for (std::size_t k = 0; k < r.failures.size(); ++k) {
    const BondFailure& b = r.failures[k];
    store::EventRow e;
    e.step = b.step;
    e.time = b.time;
    e.displacement = have_x ? r.failure_x[k] : std::numeric_limits<double>::quiet_NaN();
    e.x = b.x;
    e.y = b.y;
    e.particle_i = b.id_i;
    e.particle_j = b.id_j;
    e.type = event_type(b.type);
    e.f = b.f;
    e.fn = b.fn;
    e.fs = b.fs;
    e.m = b.m;
    out.events.push_back(e);
  }
  std::set<std::string> labels;
  for (const std::string& path : r.artifacts) {
    std::filesystem::path p(path);
    store::ArtifactRow a;
    // Labels are unique per run (the table's key): a repeated file name gets "#2", "#3".
    const std::string stem = p.filename().empty() ? path : p.filename().string();
    a.label = stem;
    for (int k = 2; !labels.insert(a.label).second; ++k) a.label = stem + "#" + std::to_string(k);
    a.kind = p.extension().string();
    if (!a.kind.empty() && a.kind[0] == '.') a.kind.erase(0, 1);
    std::transform(a.kind.begin(), a.kind.end(), a.kind.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (a.kind.empty()) a.kind = "file";
    std::error_code ec;
    // A database given without a folder ("db.sqlite") lies in the working directory.
    const auto abs = std::filesystem::absolute(p, ec).lexically_normal();
    const auto base = std::filesystem::absolute(db_dir.empty() ? std::filesystem::path(".") : db_dir, ec).lexically_normal();
    const auto rel = abs.lexically_relative(base);
    a.path = !rel.empty() && rel.native().rfind("..", 0) != 0 ? rel.string() : abs.string();
    out.artifacts.push_back(std::move(a));
  }
  return out;
}

}  // namespace dem::runs
