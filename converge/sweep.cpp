#include "converge/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "engine/lab/quasi_static.hpp"
#include "common/errors.hpp"
#include "common/format.hpp"
#include "common/code_identity.hpp"
#include "common/stable_hash.hpp"
#include "store/run_queue.hpp"
#include "runs/lab_record.hpp"

namespace dem::converge {

namespace {

std::string num(double v) { return format_number(v); }


}  // namespace

std::string campaign_name(const std::string& test, Knob knob) { return "converge " + test + " " + to_string(knob); }

std::string run_key(const RunConfig& c, const std::string& code_version) {
  return dem::stable_hash("convergence\n" + c.spec.test + "\n" + c.to_json().dump() + "\n" + code_version);
}

SweepReport run_sweep(store::ResultsDb& db, const SweepRequest& request, const Runner& runner, std::ostream* log,
                      const std::string& code_version, const std::atomic<bool>* stop) {
  if (request.values.empty()) throw InputError("--values: give at least one knob value");
  if (request.seeds.empty()) throw InputError("--seeds: give at least one seed");
  const double threshold = request.inertial_threshold > 0 ? request.inertial_threshold : lab::kQuasiStaticInertialNumber;
  // Validate every value before running anything.
  std::vector<RunConfig> configs;
  const std::vector<std::string> loadings = request.loadings.empty() ? std::vector<std::string>{""} : request.loadings;
  for (const std::string& loading : loadings)
    for (double v : request.values)
      for (std::uint64_t seed : request.seeds)
        configs.push_back(apply_knob(request.base, request.knob, v, seed, loading));

  SweepReport rep;
  const nlohmann::json spec = {{"test", request.base.test},
                               {"knob", to_string(request.knob)},
                               {"base", request.base.to_json()}};
  rep.campaign_id = db.ensure_campaign("convergence", campaign_name(request.base.test, request.knob), spec, code_version,
                                       to_json(code_identity()));
  std::vector<store::QueueJob> jobs;
  std::vector<std::string> labels;
  for (const RunConfig& c : configs) {
    store::QueueJob job;
    store::RunRequest& rq = job.request;
    rq.campaign_id = rep.campaign_id;
    rq.run_key = run_key(c, code_version);
    rq.scene = lab::lab_test(c.spec.test, "converge").name;
    rq.params = c.to_json();
    rq.seed = static_cast<std::int64_t>(c.seed);
    if (c.spec.spec.contains("alpha")) rq.alpha = c.spec.spec.at("alpha").get<double>();
    if (c.spec.spec.contains("normal_stress")) rq.normal_stress = c.spec.spec.at("normal_stress").get<double>();
    const std::string loading = lab::to_string(c.spec.settings.loading);
    const std::string control = loading == fixed_loading() ? "" : " " + loading;
    rq.group_key = to_string(c.knob) + "=" + num(c.value) + control;
    rq.coordinates = {{to_string(c.knob), c.value}, {"seed", static_cast<double>(c.seed)}};
    rq.code = to_json(code_identity());
    labels.push_back(c.spec.test + " " + to_string(c.knob) + " = " + num(c.value) + control + " seed " +
                     std::to_string(c.seed));
    job.run = [&, c, label = labels.back()](const store::Claim&) {
      const lab::LabResult out = runner(c);
      store::RunResult res = runs::to_run_result(out, 1, std::filesystem::path(db.path()).parent_path());
      const double peak = out.outcomes.count("peak_stress") ? out.outcomes.at("peak_stress") : NAN;
      const lab::QuasiStaticCheck q =
          lab::quasi_static_warning(c.strain_rate(), c.spec.d_mean(), c.spec.params.density, peak, threshold);
      res.outcomes["knob_value"] = c.value;
      res.outcomes["d_mean"] = c.spec.d_mean();
      res.outcomes["dt_factor"] = c.spec.settings.dt_factor;
      res.outcomes["loading_speed"] = c.spec.settings.loading_speed;
      res.outcomes["local_damping"] = c.spec.settings.local_damping;
      res.outcomes["strain_rate"] = c.strain_rate();
      res.outcomes["inertial_number"] = q.inertial_number;
      res.outcomes["quasi_static"] = q.quasi_static ? 1.0 : 0.0;
      res.outcomes["quasi_static_threshold"] = threshold;
      res.outcomes["particle_steps"] = static_cast<double>(out.particles) * static_cast<double>(out.steps);
      if (log)
        *log << label << ": " << out.particles << " particles, " << out.steps << " steps, " << num(out.wall_s)
             << " s, peak " << num(peak / 1e6) << " MPa, I = " << num(q.inertial_number) << "\n";
      if (!q.quasi_static) {
        rep.warnings.push_back(label + ": " + q.message);
        if (log) *log << label << ": " << q.message << "\n";
      }
      return res;
    };
    jobs.push_back(std::move(job));
  }
  store::QueueCallbacks callbacks;
  callbacks.finished = [&](std::size_t k, const store::JobReport& r) {
    switch (r.outcome) {
      case store::JobOutcome::complete: ++rep.ran; break;
      case store::JobOutcome::already_complete:
        ++rep.skipped;
        if (log) *log << labels[k] << ": complete, skipped\n";
        break;
      case store::JobOutcome::busy:
        ++rep.busy;
        if (log) *log << labels[k] << ": running in another process, skipped\n";
        break;
      default:
        ++rep.failed;
        rep.warnings.push_back(labels[k] + ": failed: " + r.error);
        if (log) *log << labels[k] << ": FAILED: " << r.error << "\n";
    }
  };
  for (const auto& r : store::run_jobs(&db, jobs, 1, store::QueuePolicy{}, stop, callbacks))
    if (r.outcome == store::JobOutcome::not_started || r.outcome == store::JobOutcome::interrupted) ++rep.stopped;
  return rep;
}

std::vector<RunRecord> load_runs(const store::ResultsDb& db, const std::string& test, std::optional<Knob> knob) {
  const store::QueryResult q = db.query(
      "SELECT c.campaign_id, c.name, r.run_id, r.params_json, r.seed, r.wall_s, o.name, o.value "
      "FROM campaigns c JOIN runs r ON r.campaign_id = c.campaign_id JOIN outcomes o ON o.run_id = r.run_id "
      "WHERE c.kind = 'convergence' AND r.state = 'complete' AND r.scene = ?1 ORDER BY r.run_id, o.name",
      {lab::lab_test(test, "converge").name});
  std::vector<RunRecord> out;
  std::int64_t current = -1;
  for (const auto& row : q.rows) {
    const std::string name = row[1].get<std::string>();
    if (name.rfind("converge " + test + " ", 0) != 0) continue;
    const std::int64_t run_id = row[2].get<std::int64_t>();
    if (run_id != current) {
      const nlohmann::json params = nlohmann::json::parse(row[3].get<std::string>());
      const Knob k = parse_knob(params.at("knob").get<std::string>());
      current = run_id;
      if (knob && k != *knob) {
        out.push_back(RunRecord{});  // placeholder, removed below
        out.back().campaign_id = -1;
        continue;
      }
      RunRecord r;
      r.campaign_id = row[0].get<std::int64_t>();
      r.knob = k;
      r.value = params.at("value").get<double>();
      r.loading = params.at("spec").at("settings").value("loading", fixed_loading());
      r.seed = params.at("seed").get<std::uint64_t>();
      r.wall_s = row[5].is_null() ? 0.0 : row[5].get<double>();
      out.push_back(std::move(r));
    }
    RunRecord& r = out.back();
    if (r.campaign_id < 0) continue;
    const double v = row[7].is_null() ? NAN : row[7].get<double>();
    r.outcomes[row[6].get<std::string>()] = v;
    if (row[6].get<std::string>() == "particle_steps") r.particle_steps = v;
  }
  std::erase_if(out, [](const RunRecord& r) { return r.campaign_id < 0; });
  return out;
}

std::vector<KnobSummary> summarize_test(const store::ResultsDb& db, const std::string& test,
                                        const std::map<Knob, double>& references,
                                        const std::vector<std::string>& outcomes) {
  const std::vector<RunRecord> runs = load_runs(db, test);
  std::vector<KnobSummary> out;
  for (Knob k : all_knobs()) {
    std::map<std::int64_t, std::vector<RunRecord>> by_campaign;
    for (const RunRecord& r : runs)
      if (r.knob == k) by_campaign[r.campaign_id].push_back(r);
    for (const auto& [id, rs] : by_campaign) {
      std::optional<double> ref;
      if (auto it = references.find(k); it != references.end()) ref = it->second;
      out.push_back(summarize(test, k, rs, ref, outcomes));
    }
  }
  return out;
}

std::vector<KnobSummary> latest_per_knob(const std::vector<KnobSummary>& summaries) {
  std::vector<KnobSummary> out;
  for (Knob k : all_knobs()) {
    const KnobSummary* best = nullptr;
    for (const KnobSummary& s : summaries)
      if (s.knob == k && (!best || s.campaign_id > best->campaign_id)) best = &s;
    if (best) out.push_back(*best);
  }
  return out;
}

}  // namespace dem::converge
