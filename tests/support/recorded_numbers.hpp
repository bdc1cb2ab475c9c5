#pragma once
// What "the same results" means for the tests that compare two databases (a sweep over MPI
// ranks against one process, merged shards against the whole sweep, a run killed and resumed
// against one never interrupted): every number a complete run records, by run key, at 17
// significant digits (outcomes but the wall time, series, failure events, the run's own
// columns), and every finished evaluation's state, objective and metrics.
#include <filesystem>
#include <string>
#include <vector>

#include "store/results_db.hpp"

namespace dem::testing {

inline std::vector<std::string> recorded_numbers(const std::filesystem::path& db) {
  const dem::store::ResultsDb d(db.string(), dem::store::Mode::read_only);
  const auto rows = d.query(
      "SELECT r.run_key, 'o', o.name, printf('%!.17g', o.value) FROM runs r JOIN outcomes o USING (run_id) "
      "  WHERE r.state = 'complete' AND o.name <> 'wall_s' "
      "UNION ALL SELECT r.run_key, 's', s.name || ':' || s.idx, printf('%!.17g %!.17g', s.x, s.y) "
      "  FROM runs r JOIN series s USING (run_id) WHERE r.state = 'complete' "
      "UNION ALL SELECT r.run_key, 'e', e.idx, printf('%d %!.17g %!.17g %!.17g %!.17g %d %d %s %!.17g %!.17g %!.17g %!.17g', "
      "  e.step, e.time, e.displacement, e.x, e.y, e.particle_i, e.particle_j, e.type, e.f, e.fn, e.fs, e.m) "
      "  FROM runs r JOIN events e USING (run_id) WHERE r.state = 'complete' "
      "UNION ALL SELECT r.run_key, 'r', r.scene, r.params_json || ' ' || r.particles || ' ' || r.steps || ' ' || "
      "  coalesce(r.group_key, '') FROM runs r WHERE r.state = 'complete' "
      "UNION ALL SELECT e.eval_key, 'v', e.idx, printf('%s %!.17g', e.state, e.objective) FROM evaluations e WHERE e.state <> 'running' "
      "UNION ALL SELECT v.eval_key, 'm', m.name, printf('%!.17g %!.17g %!.17g', m.mean, m.scatter, m.rel_error) "
      "  FROM evaluations v JOIN evaluation_metrics m USING (evaluation_id) "
      "ORDER BY 1, 2, 3");
  std::vector<std::string> out;
  for (const auto& r : rows.rows) out.push_back(r[0].get<std::string>() + " " + r[1].get<std::string>() + " " + r[2].dump() + " " + r[3].dump());
  return out;
}

}  // namespace dem::testing
