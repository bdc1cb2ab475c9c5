#include "store/shard_merge.hpp"

#include <chrono>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "common/atomic_file.hpp"
#include "common/errors.hpp"

namespace dem::store {

namespace {

namespace fs = std::filesystem;

double number_or_nan(const nlohmann::json& v) {
  return v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
}
std::optional<double> optional_number(const nlohmann::json& v) {
  return v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt;
}
std::string text_or_empty(const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : std::string(); }

struct CampaignIdentity {
  std::int64_t id = 0;
  std::string name, spec_json, spec_hash, code_version, revision;
  nlohmann::json code;
};

std::string revision_of(const nlohmann::json& code) {
  if (!code.is_object() || !code.contains("revision")) return "?";
  return code.at("revision").get<std::string>() + (code.value("dirty", false) ? " (dirty)" : "");
}

std::vector<CampaignIdentity> sweep_campaigns(const ResultsDb& shard) {
  const QueryResult kinds = shard.query("SELECT DISTINCT kind FROM campaigns WHERE kind <> 'sweep'");
  if (!kinds.rows.empty())
    throw InputError("shard " + shard.path() + " holds a " + kinds.rows[0][0].get<std::string>() +
                     " campaign: a shard holds the runs of `study sweep --shard` only");
  const QueryResult rows =
      shard.query("SELECT campaign_id, name, spec_json, spec_hash, code_version, code_json FROM campaigns ORDER BY name, spec_hash");
  std::vector<CampaignIdentity> out;
  for (const auto& r : rows.rows) {
    CampaignIdentity c;
    c.id = r[0].get<std::int64_t>();
    c.name = r[1].get<std::string>();
    c.spec_json = r[2].get<std::string>();
    c.spec_hash = r[3].get<std::string>();
    c.code_version = r[4].get<std::string>();
    c.code = nlohmann::json::parse(text_or_empty(r[5]).empty() ? "{}" : r[5].get<std::string>());
    c.revision = revision_of(c.code);
    out.push_back(std::move(c));
  }
  if (out.empty()) throw InputError("shard " + shard.path() + " holds no campaign");
  return out;
}

// What differs between two shards' campaign lists, or "".
std::string difference(const std::vector<CampaignIdentity>& a, const std::vector<CampaignIdentity>& b) {
  if (a.size() != b.size())
    return std::to_string(b.size()) + " campaign(s) against " + std::to_string(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].name != b[k].name) return "campaign '" + b[k].name + "' against '" + a[k].name + "'";
    if (a[k].spec_hash != b[k].spec_hash)
      return "campaign '" + b[k].name + "' with spec hash " + b[k].spec_hash + " against " + a[k].spec_hash +
             " (other parameters, scale or settings)";
    if (a[k].code_version != b[k].code_version)
      return "code version '" + b[k].code_version + "' against '" + a[k].code_version + "'";
    if (a[k].revision != b[k].revision) return "revision " + b[k].revision + " against " + a[k].revision;
  }
  return "";
}

// An artifact as the target stores it. A file below the shard's folder is copied to the same
// place below the target's folder (so that the merged results are one movable folder) and
// stored relative to it; any other path is kept, made absolute.
std::string rebased(const std::string& stored, const fs::path& shard_dir, const fs::path& target_dir) {
  if (stored.empty()) return stored;
  const fs::path source = fs::weakly_canonical(fs::path(stored).is_relative() ? shard_dir / stored : fs::path(stored));
  const fs::path rel = source.lexically_relative(fs::weakly_canonical(shard_dir));
  if (rel.empty() || *rel.begin() == ".." || !fs::is_regular_file(source)) return source.string();
  const fs::path copy = target_dir / rel;
  if (fs::weakly_canonical(copy) != source) {
    fs::create_directories(copy.parent_path());
    write_atomically(copy.string(), [&](const std::string& tmp) { fs::copy_file(source, tmp, fs::copy_options::overwrite_existing); });
  }
  return rel.generic_string();
}

RunRequest request_of(const ResultsDb& shard, const std::vector<nlohmann::json>& row, std::int64_t campaign_id) {
  RunRequest r;
  r.campaign_id = campaign_id;
  r.run_key = row[1].get<std::string>();
  r.scene = row[2].get<std::string>();
  r.params = nlohmann::json::parse(row[3].get<std::string>());
  r.alpha = optional_number(row[4]);
  if (row[5].is_number_integer()) r.seed = row[5].get<std::int64_t>();
  r.normal_stress = optional_number(row[6]);
  r.scale = text_or_empty(row[7]);
  r.parameter_set = text_or_empty(row[8]);
  r.parameters_source = text_or_empty(row[9]);
  r.group_key = text_or_empty(row[10]);
  r.code = nlohmann::json::parse(text_or_empty(row[12]).empty() ? "{}" : row[12].get<std::string>());
  const QueryResult coords =
      shard.query("SELECT name, value, number FROM run_coordinates WHERE run_id = ?1 ORDER BY name", {row[0]});
  // A number is stored as its JSON text beside its value: parsing the text gives it back as written.
  for (const auto& c : coords.rows)
    r.coordinates.emplace_back(c[0].get<std::string>(), c[2].is_number() ? nlohmann::json::parse(c[1].get<std::string>()) : c[1]);
  return r;
}

RunResult result_of(const ResultsDb& shard, const std::vector<nlohmann::json>& row, const fs::path& shard_dir,
                    const fs::path& target_dir) {
  const nlohmann::json run_id = row[0];
  RunResult r;
  r.wall_s = number_or_nan(row[13]);
  r.threads = row[14].is_number() ? row[14].get<int>() : 0;
  r.particles = row[15].is_number() ? row[15].get<std::int64_t>() : 0;
  r.steps = row[16].is_number() ? row[16].get<std::int64_t>() : 0;
  for (const auto& o : shard.query("SELECT name, value FROM outcomes WHERE run_id = ?1", {run_id}).rows)
    r.outcomes[o[0].get<std::string>()] = number_or_nan(o[1]);
  std::map<std::string, SeriesData> series;
  for (const auto& p : shard.query("SELECT name, x, y FROM series WHERE run_id = ?1 ORDER BY name, idx", {run_id}).rows) {
    SeriesData& s = series[p[0].get<std::string>()];
    s.name = p[0].get<std::string>();
    s.x.push_back(number_or_nan(p[1]));
    s.y.push_back(number_or_nan(p[2]));
  }
  for (auto& [name, s] : series) r.series.push_back(std::move(s));
  for (const auto& e : shard.query("SELECT step, time, displacement, x, y, particle_i, particle_j, type, f, fn, fs, m "
                                   "FROM events WHERE run_id = ?1 ORDER BY idx",
                                   {run_id})
                           .rows) {
    EventRow ev;
    ev.step = e[0].is_number() ? e[0].get<std::int64_t>() : 0;
    ev.time = number_or_nan(e[1]);
    ev.displacement = number_or_nan(e[2]);
    ev.x = number_or_nan(e[3]);
    ev.y = number_or_nan(e[4]);
    ev.particle_i = e[5].is_number() ? e[5].get<std::int32_t>() : 0;
    ev.particle_j = e[6].is_number() ? e[6].get<std::int32_t>() : 0;
    ev.type = text_or_empty(e[7]);
    ev.f = number_or_nan(e[8]);
    ev.fn = number_or_nan(e[9]);
    ev.fs = number_or_nan(e[10]);
    ev.m = number_or_nan(e[11]);
    r.events.push_back(std::move(ev));
  }
  for (const auto& a : shard.query("SELECT label, kind, path FROM artifacts WHERE run_id = ?1 ORDER BY label", {run_id}).rows)
    r.artifacts.push_back({a[0].get<std::string>(), a[1].get<std::string>(), rebased(a[2].get<std::string>(), shard_dir, target_dir)});
  return r;
}

fs::path folder_of(const std::string& db) {
  const fs::path p = fs::path(db).parent_path();
  return p.empty() ? fs::path(".") : p;
}

}  // namespace

std::vector<ShardMergeReport> merge_shards(const std::string& target_path, const std::vector<std::string>& shards,
                                           double stale_after_s) {
  if (shards.empty()) throw InputError("study merge: give at least one shard database");
  // Everything is checked before anything is written.
  std::vector<ResultsDb> open;
  std::vector<std::vector<CampaignIdentity>> campaigns;
  std::set<fs::path> seen;
  const fs::path target_file = fs::weakly_canonical(target_path);
  for (const auto& path : shards) {
    if (!fs::is_regular_file(path)) throw InputError("shard '" + path + "': no such database file");
    const fs::path canonical = fs::weakly_canonical(path);
    if (canonical == target_file) throw InputError("shard '" + path + "' is the --into database itself");
    if (!seen.insert(canonical).second) throw InputError("shard '" + path + "' is given twice");
    std::optional<ResultsDb> opened;
    try {
      opened.emplace(path, Mode::read_only);
    } catch (const std::exception& e) {
      throw InputError("shard '" + path + "' is not a results database: " + e.what());
    }
    ResultsDb& shard = *opened;
    if (shard.schema_version() != ResultsDb::kSchemaVersion)
      throw InputError("shard '" + path + "' is at schema version " + std::to_string(shard.schema_version()) +
                       ", this study at " + std::to_string(ResultsDb::kSchemaVersion) + ": run `study upgrade --db " +
                       path + "` first");
    campaigns.push_back(sweep_campaigns(shard));
    if (const std::string d = difference(campaigns.front(), campaigns.back()); !d.empty())
      throw InputError("shard '" + path + "' is not a shard of the same campaign as '" + shards.front() + "': " + d);
    open.push_back(std::move(shard));
  }
  ResultsDb target(target_path);  // created only once every shard has passed
  for (const auto& c : campaigns.front()) {
    const QueryResult there = target.query(
        "SELECT code_version FROM campaigns WHERE kind = 'sweep' AND name = ?1 AND spec_hash = ?2", {c.name, c.spec_hash});
    if (!there.rows.empty() && there.rows[0][0].get<std::string>() != c.code_version)
      throw InputError("the target " + target.path() + " holds campaign '" + c.name + "' run by code version '" +
                       there.rows[0][0].get<std::string>() + "', the shards by '" + c.code_version + "'");
  }

  std::vector<ShardMergeReport> reports;
  for (std::size_t s = 0; s < open.size(); ++s) {
    const ResultsDb& shard = open[s];
    ShardMergeReport report;
    report.shard = shards[s];
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& c : campaigns[s]) {
      const std::int64_t id =
          target.ensure_campaign("sweep", c.name, nlohmann::json::parse(c.spec_json), c.code_version, c.code);
      const QueryResult runs = shard.query(
          "SELECT run_id, run_key, scene, params_json, alpha, seed, normal_stress, scale, parameter_set, "
          "parameters_source, group_key, state, code_json, wall_s, threads, particles, steps "
          "FROM runs WHERE campaign_id = ?1 ORDER BY run_id",
          {c.id});
      for (const auto& row : runs.rows) {
        const RunRequest request = request_of(shard, row, id);
        const auto state = target.run_state(request.run_key);
        if (state == std::optional<std::string>("complete")) {
          ++report.already;
          continue;
        }
        if (row[11].get<std::string>() != "complete") {
          if (!state) target.enqueue_run(request);
          ++report.incomplete;
          continue;
        }
        target.enqueue_run(request);
        const Claim claim = target.claim_run(request, stale_after_s);
        if (claim.status == ClaimStatus::already_complete) {
          ++report.already;
        } else if (claim.status == ClaimStatus::busy) {
          ++report.busy;
        } else if (target.complete_run(claim, result_of(shard, row, folder_of(shard.path()), folder_of(target.path())))) {
          ++report.added;
        } else {
          ++report.busy;
        }
      }
    }
    report.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    reports.push_back(report);
  }
  return reports;
}

}  // namespace dem::store
