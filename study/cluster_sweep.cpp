#include "study/cluster_sweep.hpp"

#include <unistd.h>

#include <stdexcept>
#include <string>

#include "cluster/server.hpp"

namespace dem::study {

namespace {

// Every regular file below dir, with its path relative to root.
std::vector<cluster::ServedRun::File> files_below(const std::filesystem::path& dir, const std::filesystem::path& root) {
  std::vector<cluster::ServedRun::File> out;
  if (!std::filesystem::is_directory(dir)) return out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.push_back({e.path(), std::filesystem::relative(e.path(), root).generic_string()});
  return out;
}

}  // namespace

std::vector<RunPlan> shard_of(const std::vector<RunPlan>& runs, int index, int count) {
  if (count < 1 || index < 1 || index > count)
    throw std::invalid_argument("shard " + std::to_string(index) + "/" + std::to_string(count) + " does not exist");
  std::vector<RunPlan> out;
  for (std::size_t k = static_cast<std::size_t>(index - 1); k < runs.size(); k += static_cast<std::size_t>(count))
    out.push_back(runs[k]);
  return out;
}

int serve_sweep(cluster::Transport& transport, const std::vector<RunPlan>& runs, const LabRunner& runner,
                const ServeSweepOptions& options) {
  // With artifacts sent to rank 0, this rank's scratch folder stands in for rank 0's database
  // folder, so that the stored relative paths are the same on both sides.
  PlannedRunSite site = options.site;
  std::filesystem::path scratch;
  if (options.artifacts == ArtifactRoute::send && !site.field_root.empty()) {
    scratch = std::filesystem::temp_directory_path() /
              ("dem-study-rank" + std::to_string(transport.rank()) + "-" + std::to_string(::getpid()));
    site.field_root = (scratch / std::filesystem::relative(site.field_root, site.db_dir)).string();
    site.db_dir = scratch;
  }
  const auto handler = [&](const nlohmann::json& work, const std::function<void(const cluster::Progress&)>& progress) {
    const auto index = work.at("index").get<std::size_t>();
    const std::string key = work.at("run_key").get<std::string>();
    if (index >= runs.size() || runs[index].run_key != key)
      throw std::runtime_error("the plan on rank " + std::to_string(transport.rank()) +
                               " differs from rank 0's at run " + std::to_string(index + 1) + " (key " + key +
                               "): did an input file change while the job started?");
    cluster::ServedRun served;
    served.result = run_planned(runs[index], runner, site, [&](const lab::ProgressPoint& p) {
      progress({p.x, p.stress, p.failures});
    });
    if (!scratch.empty()) served.files = files_below(std::filesystem::path(site.field_root) / key, scratch);
    return served;
  };
  cluster::ServeOptions serve;
  serve.stop = options.stop;
  const int served = cluster::serve(transport, handler, serve);
  if (!scratch.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(scratch, ec);
  }
  return served;
}

}  // namespace dem::study
