#include "study/queries.hpp"

#include <algorithm>
#include <map>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/errors.hpp"
#include "common/format.hpp"
#include "engine/lab/lab_registry.hpp"
#include "engine/lab/outcome_units.hpp"

namespace dem::study {

namespace {

std::string cell_text(const nlohmann::json& v) {
  if (v.is_null()) return "-";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isnan(d)) return "nan";
    return format_number(d, 6);
  }
  return v.dump();
}

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void require_run(const store::ResultsDb& db, std::int64_t run_id) {
  const auto q = db.query("SELECT COUNT(*) FROM runs WHERE run_id = ?1", {run_id});
  if (q.rows.at(0).at(0).get<std::int64_t>() == 0)
    throw InputError("run " + std::to_string(run_id) + " does not exist in " + db.path() +
                     " (see `study summary` or `study query \"SELECT run_id, state FROM runs\"`)");
}

nlohmann::json row_object(const store::QueryResult& q, std::size_t row) {
  nlohmann::json o = nlohmann::json::object();
  for (std::size_t c = 0; c < q.columns.size(); ++c) o[q.columns[c]] = q.rows.at(row).at(c);
  return o;
}

constexpr const char* kRunSummarySql =
    "SELECT run_id, campaign, parameter_set, group_key, seed, crack_init_stress, peak_stress, residual_stress, "
    "failures_total, failures_tension_side, failures_compression_side, compression_side_ratio FROM run_summary "
    "WHERE (?1 IS NULL OR campaign = ?1) ORDER BY campaign, parameter_set, normal_stress, scale, alpha, group_key, seed, run_id";

constexpr const char* kGroupSummarySql =
    "SELECT campaign, parameter_set, group_key, runs, crack_init_stress_mean, crack_init_stress_sd, "
    "peak_stress_mean, peak_stress_sd, residual_stress_mean, residual_stress_sd, compression_side_ratio_mean, "
    "compression_side_ratio_sd FROM group_summary WHERE (?1 IS NULL OR campaign = ?1) "
    "ORDER BY campaign, parameter_set, normal_stress, scale, alpha, group_key";

// The summary as a person reads it: stresses in kPa with 4 significant digits and the unit in
// the header, failure counts and the compression-side share under short names (CSV and JSON
// keep the SI columns of the views).
store::QueryResult readable_summary(const store::QueryResult& q) {
  static const std::vector<std::pair<std::string, std::string>> renames = {
      {"failures_total", "failures"},
      {"failures_tension_side", "tension_side"},
      {"failures_compression_side", "compr_side"},
      {"compression_side_ratio", "compr_share"}};
  store::QueryResult out;
  std::vector<bool> stress(q.columns.size(), false), ratio(q.columns.size(), false);
  for (std::size_t c = 0; c < q.columns.size(); ++c) {
    std::string name = q.columns[c];
    if (const auto at = name.find("_stress"); at != std::string::npos) {
      stress[c] = true;
      name = name.substr(0, at) + name.substr(at + 7);
      if (name.size() > 5 && name.compare(name.size() - 5, 5, "_mean") == 0) name.resize(name.size() - 5);
      name += "_kPa";
    }
    for (const auto& [from, to] : renames)
      if (name.rfind(from, 0) == 0) name = to + name.substr(from.size());
    if (name.size() > 5 && name.compare(name.size() - 5, 5, "_mean") == 0) name.resize(name.size() - 5);
    ratio[c] = name.rfind("compr_share", 0) == 0;
    out.columns.push_back(name);
  }
  for (const auto& row : q.rows) {
    std::vector<nlohmann::json> line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      const nlohmann::json& v = row[c];
      // rounded, and kept a number so that the column stays right-aligned
      if (v.is_number() && stress[c]) line.emplace_back(std::stod(format_number(v.get<double>() / 1e3, 4)));
      else if (v.is_number() && ratio[c]) line.emplace_back(std::stod(format_number(v.get<double>(), 3)));
      else line.push_back(v);
    }
    out.rows.push_back(std::move(line));
  }
  return out;
}

// The columns that fit 100 characters: one table per campaign and parameter set (named in
// its title line), group tables with "mean ± sd" cells; --wide keeps every column.
std::string compact_summary(const store::QueryResult& q, bool groups) {
  const auto col = [&](const std::string& name) {
    for (std::size_t c = 0; c < q.columns.size(); ++c)
      if (q.columns[c] == name) return static_cast<std::ptrdiff_t>(c);
    return std::ptrdiff_t{-1};
  };
  const std::vector<std::string> keep =
      groups ? std::vector<std::string>{"group_key", "runs", "crack_init_kPa", "peak_kPa", "residual_kPa", "compr_share"}
             : std::vector<std::string>{"run_id", "group_key", "seed", "crack_init_kPa", "peak_kPa", "residual_kPa",
                                        "failures", "compr_share"};
  const auto text_of = [](const nlohmann::json& v) {
    return v.is_null() ? std::string("-") : v.is_number() ? format_number(v.get<double>(), 4) : v.get<std::string>();
  };
  std::string out;
  std::map<std::string, store::QueryResult> parts;  // by "campaign X, parameter set Y", in that order
  std::vector<std::string> order;
  const auto campaign = col("campaign"), parameter_set = col("parameter_set");
  for (const auto& row : q.rows) {
    const std::string title = "campaign " + (campaign >= 0 ? text_of(row[campaign]) : "?") + ", parameter set " +
                              (parameter_set >= 0 ? text_of(row[parameter_set]) : "?");
    auto [it, fresh] = parts.try_emplace(title);
    if (fresh) {
      order.push_back(title);
      for (const auto& k : keep)
        if (col(k) >= 0) it->second.columns.push_back(k + (groups && k != "group_key" && k != "runs" ? " (sd)" : ""));
    }
    std::vector<nlohmann::json> line;
    for (const auto& k : keep) {
      const auto c = col(k);
      if (c < 0) continue;
      const auto sd = groups ? col(k == "compr_share" ? "compr_share_sd" : k.substr(0, k.size() - 4) + "_sd_kPa") : -1;
      if (sd >= 0 && k != "group_key" && k != "runs")
        line.emplace_back(text_of(row[c]) + " (" + text_of(row[sd]) + ")");
      else
        line.push_back(row[c]);
    }
    it->second.rows.push_back(std::move(line));
  }
  for (const auto& title : order) out += "  " + title + "\n" + format_table(parts.at(title));
  return out;
}

// ---- tests other than the direct shear: from the outcome_summary view, any registered test ----

// The scenes of the selection's complete runs.
std::vector<std::string> scenes_of(const store::ResultsDb& db, const nlohmann::json& campaign) {
  const auto q = db.query("SELECT DISTINCT r.scene FROM runs r JOIN campaigns c ON c.campaign_id = r.campaign_id "
                          "WHERE r.state = 'complete' AND (?1 IS NULL OR c.name = ?1) ORDER BY r.scene",
                          {campaign});
  std::vector<std::string> out;
  for (const auto& row : q.rows) out.push_back(row[0].get<std::string>());
  return out;
}

// Long form, SI: one row per run and outcome, or per group and outcome with mean and sd.
store::QueryResult outcome_rows(const store::ResultsDb& db, const nlohmann::json& campaign, const std::string& scene,
                                bool groups) {
  if (groups)
    return db.query("SELECT c.name AS campaign, s.scene, s.parameter_set, s.group_key, s.outcome, s.runs, s.mean, s.sd "
                    "FROM outcome_summary s JOIN campaigns c ON c.campaign_id = s.campaign_id "
                    "WHERE s.scene = ?2 AND (?1 IS NULL OR c.name = ?1) "
                    "ORDER BY c.name, s.parameter_set, s.group_key, s.outcome",
                    {campaign, scene});
  return db.query("SELECT r.run_id, c.name AS campaign, r.scene, r.parameter_set, r.group_key, r.seed, "
                  "o.name AS outcome, o.value FROM runs r JOIN campaigns c ON c.campaign_id = r.campaign_id "
                  "JOIN outcomes o ON o.run_id = r.run_id "
                  "WHERE r.state = 'complete' AND r.scene = ?2 AND (?1 IS NULL OR c.name = ?1) "
                  "ORDER BY c.name, r.parameter_set, r.group_key, r.seed, r.run_id, o.name",
                  {campaign, scene});
}

// The long form as one table per campaign and parameter set, a row per run or group and a
// column per outcome in its catalogue display unit ("E_GPa"; groups "mean (sd)"): the test's
// key outcomes and failures, or every outcome it reports when `wide`.
std::string outcome_tables(const store::QueryResult& q, const lab::LabTestType& test, bool groups, bool wide) {
  std::vector<std::string> shown = wide ? test.outcomes : test.key_outcomes;
  if (!wide) shown.push_back("failures_total");
  const auto at = [&q](const std::string& name) {
    return static_cast<std::size_t>(std::find(q.columns.begin(), q.columns.end(), name) - q.columns.begin());
  };
  const std::size_t campaign = at("campaign"), parameter_set = at("parameter_set"), group = at("group_key"),
                    outcome = at("outcome");
  const auto display = [](const std::string& name, double v) {
    const lab::OutcomeInfo* i = lab::find_outcome(name);
    return format_number(i ? v / i->display_scale : v, 4);
  };
  const auto header = [](const std::string& name) {
    const lab::OutcomeInfo* i = lab::find_outcome(name);
    return i && !i->display_unit.empty() ? name + "_" + i->display_unit : name;
  };
  // A line: its leading cells (group, or run, group and seed), then a cell per outcome.
  struct Line {
    std::vector<nlohmann::json> lead;
    std::map<std::string, std::string> cells;
  };
  std::vector<std::string> order;
  std::map<std::string, std::vector<Line>> parts;
  for (const auto& row : q.rows) {
    const std::string title = "campaign " + row[campaign].get<std::string>() + ", parameter set " +
                              row[parameter_set].get<std::string>();
    const std::vector<nlohmann::json> id =
        groups ? std::vector<nlohmann::json>{row[group]} : std::vector<nlohmann::json>{row[at("run_id")], row[group], row[at("seed")]};
    auto [it, fresh] = parts.try_emplace(title);
    if (fresh) order.push_back(title);
    auto& lines = it->second;
    if (lines.empty() || lines.back().lead != id) lines.push_back({id, {}});
    const std::string name = row[outcome].get<std::string>();
    const nlohmann::json& v = row[at(groups ? "mean" : "value")];
    std::string cell = v.is_number() ? display(name, v.get<double>()) : "-";
    if (groups) {
      const nlohmann::json& sd = row[at("sd")];
      cell += " (" + (sd.is_number() ? display(name, sd.get<double>()) : std::string("-")) + ")";
      lines.back().cells["runs"] = cell_text(row[at("runs")]);
    }
    lines.back().cells[name] = cell;
  }
  std::string out;
  for (const auto& title : order) {
    store::QueryResult t;
    t.columns = groups ? std::vector<std::string>{"group_key", "runs"} : std::vector<std::string>{"run_id", "group_key", "seed"};
    for (const auto& name : shown) t.columns.push_back(header(name) + (groups ? " (sd)" : ""));
    for (const auto& [lead, cells] : parts.at(title)) {
      std::vector<nlohmann::json> line = lead;
      if (groups) line.emplace_back(cells.count("runs") ? cells.at("runs") : "-");
      for (const auto& name : shown) line.emplace_back(cells.count(name) ? cells.at(name) : "-");
      t.rows.push_back(std::move(line));
    }
    out += "  " + title + "\n" + format_table(t);
  }
  return out;
}

}  // namespace

std::string format_table(const store::QueryResult& result) {
  const std::size_t n = result.columns.size();
  std::vector<std::size_t> width(n, 0);
  std::vector<bool> numeric(n, true);
  std::vector<std::vector<std::string>> cells;
  for (std::size_t c = 0; c < n; ++c) width[c] = result.columns[c].size();
  for (const auto& row : result.rows) {
    std::vector<std::string> line;
    for (std::size_t c = 0; c < n; ++c) {
      line.push_back(cell_text(row[c]));
      width[c] = std::max(width[c], line.back().size());
      if (row[c].is_string()) numeric[c] = false;
    }
    cells.push_back(std::move(line));
  }
  std::ostringstream out;
  auto emit = [&](const std::vector<std::string>& line) {
    for (std::size_t c = 0; c < n; ++c) {
      const std::size_t pad = width[c] - line[c].size();
      if (c) out << "  ";
      if (numeric[c]) out << std::string(pad, ' ') << line[c];
      else out << line[c] << (c + 1 < n ? std::string(pad, ' ') : "");
    }
    out << "\n";
  };
  emit(result.columns);
  for (const auto& line : cells) emit(line);
  if (result.rows.empty()) out << "(no rows)\n";
  return out.str();
}

std::string format_result(const store::QueryResult& result, Format format) {
  switch (format) {
    case Format::csv: return store::format_csv(result);
    case Format::json: return store::format_json(result);
    case Format::text: break;
  }
  return format_table(result);
}

std::string list_campaigns(const store::ResultsDb& db, Format format, double stale_after_s) {
  const auto q = db.query(
      "SELECT c.campaign_id, c.kind, c.name, c.code_version, "
      "strftime('%Y-%m-%d %H:%M', c.created_at, 'unixepoch') AS created, COUNT(r.run_id) AS runs, "
      "COALESCE(SUM(r.state = 'queued'), 0) AS queued, "
      "COALESCE(SUM(r.state = 'running' AND r.heartbeat_at >= ?1), 0) AS running, "
      "COALESCE(SUM(r.state = 'running' AND (r.heartbeat_at IS NULL OR r.heartbeat_at < ?1)), 0) AS stale, "
      "COALESCE(SUM(r.state = 'complete'), 0) AS complete, COALESCE(SUM(r.state = 'failed'), 0) AS failed "
      "FROM campaigns c LEFT JOIN runs r ON r.campaign_id = c.campaign_id "
      "GROUP BY c.campaign_id ORDER BY c.campaign_id",
      {unix_now() - stale_after_s});
  if (format != Format::text) return format_result(q, format);
  std::string out = "database " + db.path() + "\n";
  if (q.rows.empty()) return out + "no campaigns yet (run `study sweep`)\n";
  return out + format_table(q);
}

std::string show_run(const store::ResultsDb& db, std::int64_t run_id, Format format) {
  if (format == Format::csv) throw InputError("study show prints text or --json, not --csv");
  require_run(db, run_id);
  const auto run = db.query(
      "SELECT r.run_id, r.run_key, r.state, r.attempt, r.campaign_id, c.name AS campaign, r.scene, r.alpha, r.seed, "
      "r.normal_stress, r.scale, strftime('%Y-%m-%d %H:%M:%S', r.started_at, 'unixepoch') AS started, "
      "strftime('%Y-%m-%d %H:%M:%S', r.finished_at, 'unixepoch') AS finished, r.wall_s, r.host, r.pid, r.threads, "
      "r.particles, r.steps, r.error, r.params_json FROM runs r JOIN campaigns c ON c.campaign_id = r.campaign_id "
      "WHERE r.run_id = ?1",
      {run_id});
  const auto outcomes = db.query("SELECT name, value FROM outcomes WHERE run_id = ?1 ORDER BY name", {run_id});
  const auto series = db.query(
      "SELECT name, COUNT(*) AS points, MIN(x) AS x_min, MAX(x) AS x_max, MIN(y) AS y_min, MAX(y) AS y_max "
      "FROM series WHERE run_id = ?1 GROUP BY name ORDER BY name",
      {run_id});
  const auto events = db.query(
      "SELECT COALESCE(type, '(none)') AS type, COUNT(*) AS events FROM events WHERE run_id = ?1 GROUP BY type "
      "ORDER BY type",
      {run_id});
  const auto artifacts =
      db.query("SELECT label, kind, path FROM artifacts WHERE run_id = ?1 ORDER BY label", {run_id});

  nlohmann::json row = row_object(run, 0);
  const nlohmann::json params = nlohmann::json::parse(row["params_json"].get<std::string>());
  row.erase("params_json");

  if (format == Format::json) {
    nlohmann::json j;
    j["run"] = row;
    j["params"] = params;
    j["outcomes"] = nlohmann::json::object();
    for (const auto& r : outcomes.rows) j["outcomes"][r[0].get<std::string>()] = r[1];
    j["series"] = nlohmann::json::object();
    for (const auto& r : series.rows) j["series"][r[0].get<std::string>()] = r[1];
    j["events"] = nlohmann::json::object();
    for (const auto& r : events.rows) j["events"][r[0].get<std::string>()] = r[1];
    j["artifacts"] = nlohmann::json::array();
    for (std::size_t k = 0; k < artifacts.rows.size(); ++k) j["artifacts"].push_back(row_object(artifacts, k));
    return j.dump(2) + "\n";
  }

  std::ostringstream out;
  out << "run " << run_id << "\n";
  std::size_t w = 0;
  for (const auto& col : run.columns) w = std::max(w, col.size());
  for (const auto& col : run.columns) {
    if (col == "params_json") continue;
    out << "  " << col << std::string(w - col.size() + 2, ' ') << cell_text(row[col]) << "\n";
  }
  out << "\nparams\n" << params.dump(2) << "\n";
  out << "\noutcomes\n" << (outcomes.rows.empty() ? "(none)\n" : format_table(outcomes));
  out << "\nseries (export with `study export " << run_id << " --series NAME --csv`)\n"
      << (series.rows.empty() ? "(none)\n" : format_table(series));
  out << "\nbond failure events\n" << (events.rows.empty() ? "(none)\n" : format_table(events));
  out << "\nartifacts\n" << (artifacts.rows.empty() ? "(none)\n" : format_table(artifacts));
  return out.str();
}

std::string summary(const store::ResultsDb& db, const std::optional<std::string>& campaign, Format format,
                    SummaryTable table, bool wide) {
  const nlohmann::json name = campaign ? nlohmann::json(*campaign) : nlohmann::json(nullptr);
  if (campaign) {
    const auto q = db.query("SELECT COUNT(*) FROM campaigns WHERE name = ?1", {name});
    if (q.rows.at(0).at(0).get<std::int64_t>() == 0)
      throw InputError("campaign '" + *campaign + "' does not exist in " + db.path() + " (see `study list`)");
  }
  if (format == Format::csv && table == SummaryTable::both)
    throw InputError("study summary --csv prints one table: add --table runs or --table groups");
  // The direct shear has its views (run_summary, group_summary); every other test is summarised
  // from outcome_summary, long form in CSV and JSON.
  std::vector<std::string> others = scenes_of(db, name);
  const bool shear = others.empty() || std::find(others.begin(), others.end(), "direct_shear") != others.end();
  others.erase(std::remove(others.begin(), others.end(), "direct_shear"), others.end());
  store::QueryResult runs, alpha;
  if (shear && table != SummaryTable::groups) runs = db.query(kRunSummarySql, {name});
  if (shear && table != SummaryTable::runs) alpha = db.query(kGroupSummarySql, {name});
  const auto long_form = [&](bool groups) {
    store::QueryResult all;
    for (const std::string& scene : others) {
      store::QueryResult q = outcome_rows(db, name, scene, groups);
      all.columns = q.columns;
      all.rows.insert(all.rows.end(), q.rows.begin(), q.rows.end());
    }
    return all;
  };
  if (format == Format::csv) {
    const bool groups = table == SummaryTable::groups;
    return shear ? store::format_csv(groups ? alpha : runs) : store::format_csv(long_form(groups));
  }
  if (format == Format::json) {
    std::vector<std::pair<std::string, store::QueryResult>> parts;
    if (shear && table != SummaryTable::groups) parts.emplace_back("run_summary", runs);
    if (shear && table != SummaryTable::runs) parts.emplace_back("group_summary", alpha);
    if (!others.empty() && table != SummaryTable::groups) parts.emplace_back("run_outcomes", long_form(false));
    if (!others.empty() && table != SummaryTable::runs) parts.emplace_back("outcome_summary", long_form(true));
    if (parts.size() == 1) return store::format_json(parts[0].second);
    std::string out = "{";
    for (std::size_t k = 0; k < parts.size(); ++k)
      out += (k ? ",\n\"" : "\"") + parts[k].first + "\":\n" + store::format_json(parts[k].second);
    return out + "}\n";
  }
  const auto shown = [&](const store::QueryResult& q, bool groups) {
    return wide ? format_table(readable_summary(q)) : compact_summary(readable_summary(q), groups);
  };
  std::string out;
  if (shear && table != SummaryTable::groups)
    out += "run_summary (complete direct shear runs; stresses in kPa, alpha in %)\n" + shown(runs, false);
  if (shear && table == SummaryTable::both) out += "\n";
  if (shear && table != SummaryTable::runs)
    out += "group_summary (mean (sample sd) over the seeds, per parameter set and swept values; kPa)\n" +
           shown(alpha, true);
  for (const std::string& scene : others) {
    const lab::LabTestType* test = lab::find_lab_test(scene);
    if (!test) continue;  // a scene no registered test stores: `study query` reads it
    if (!out.empty()) out += "\n";
    if (table != SummaryTable::groups)
      out += "runs of the " + test->name + " test (complete)\n" + outcome_tables(outcome_rows(db, name, scene, false), *test, false, wide);
    if (table == SummaryTable::both) out += "\n";
    if (table != SummaryTable::runs)
      out += test->name + " groups (mean (sample sd) over the seeds, per parameter set and swept values)\n" +
             outcome_tables(outcome_rows(db, name, scene, true), *test, true, wide);
  }
  return out;
}

std::string user_query(const store::ResultsDb& db, const std::string& sql, Format format,
                       const std::vector<nlohmann::json>& params, const store::QueryLimits& limits) {
  return format_result(db.query(sql, params, limits), format);
}

namespace {

// The CSV column of a run's abscissa, from its test in the registry ("abscissa" for a scene the
// registry does not know).
std::string abscissa_column(const store::ResultsDb& db, std::int64_t run_id) {
  const std::string scene =
      db.query("SELECT scene FROM runs WHERE run_id = ?1", {run_id}).rows.at(0).at(0).get<std::string>();
  const lab::LabTestType* test = lab::find_lab_test(scene);
  return test ? test->abscissa.column() : "abscissa";
}

// The unit a series' values are in, as a column-name suffix: stresses in Pa, the dilation in m,
// failures as counts, strains without one.
std::string series_unit_suffix(const std::string& name) {
  if (name.find("stress") != std::string::npos) return "_pa";
  if (name == "dilation") return "_m";
  if (name.rfind("failures", 0) == 0) return "_count";
  return "";
}

}  // namespace

std::string export_series(const store::ResultsDb& db, std::int64_t run_id, const std::string& name, Format format) {
  require_run(db, run_id);
  auto q = db.query("SELECT x, y FROM series WHERE run_id = ?1 AND name = ?2 ORDER BY idx", {run_id, name});
  if (q.rows.empty()) {
    const auto names = db.query("SELECT DISTINCT name FROM series WHERE run_id = ?1 ORDER BY name", {run_id});
    std::string known;
    for (const auto& r : names.rows) known += (known.empty() ? "" : ", ") + r[0].get<std::string>();
    throw InputError("run " + std::to_string(run_id) + " has no series '" + name + "' (it has: " +
                     (known.empty() ? std::string("none") : known) + ")");
  }
  q.columns = {abscissa_column(db, run_id), name + series_unit_suffix(name)};
  return format_result(q, format);
}

std::string export_events(const store::ResultsDb& db, std::int64_t run_id, Format format) {
  require_run(db, run_id);
  return format_result(db.query("SELECT idx, step, time AS time_s, displacement AS " + abscissa_column(db, run_id) +
                                    ", x AS x_m, y AS y_m, particle_i, particle_j, type, f AS stress_ratio, fn AS fn_n, "
                                    "fs AS fs_n, m AS m_nm FROM events WHERE run_id = ?1 ORDER BY idx",
                                {run_id}),
                       format);
}

}  // namespace dem::study
