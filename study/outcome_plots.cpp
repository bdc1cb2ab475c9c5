#include "study/outcome_plots.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cctype>
#include <map>
#include <set>
#include <tuple>

#include "common/format.hpp"
#include "common/statistics.hpp"
#include "engine/lab/lab_registry.hpp"
#include "engine/lab/outcome_units.hpp"
#include "plot/color.hpp"

namespace dem::study {

namespace {

// (campaign, scene, parameter set) -> its complete runs, in alpha and seed order.
using Selection = std::map<std::tuple<std::string, std::string, std::string>, std::vector<OutcomeRun>>;

Selection select_runs(const store::ResultsDb& db, const nlohmann::json& campaign) {
  const auto q = db.query(
      "SELECT c.name, r.scene, r.parameter_set, r.run_id, r.alpha, r.seed, o.name, o.value FROM runs r "
      "JOIN campaigns c ON c.campaign_id = r.campaign_id JOIN outcomes o ON o.run_id = r.run_id "
      "WHERE r.state = 'complete' AND r.scene <> 'direct_shear' AND (?1 IS NULL OR c.name = ?1) "
      "ORDER BY c.name, r.scene, r.parameter_set, r.alpha, r.seed, r.run_id, o.name",
      {campaign});
  Selection out;
  for (const auto& row : q.rows) {
    if (!lab::find_lab_test(row[1].get<std::string>())) continue;
    auto& runs = out[{row[0].get<std::string>(), row[1].get<std::string>(),
                      row[2].is_string() ? row[2].get<std::string>() : std::string()}];
    const std::int64_t id = row[3].get<std::int64_t>();
    if (runs.empty() || runs.back().id != id)
      runs.push_back({id, row[4].is_number() ? row[4].get<double>() : 0.0, row[5].is_number() ? row[5].get<std::int64_t>() : 0, {}});
    if (row[7].is_number()) runs.back().outcomes[row[6].get<std::string>()] = row[7].get<double>();
  }
  return out;
}

// "ucs (MPa)", or the bare name for a plain number.
std::string axis_label(const std::string& outcome, double& scale) {
  const lab::OutcomeInfo* i = lab::find_outcome(outcome);
  scale = i ? i->display_scale : 1.0;
  return i && !i->display_unit.empty() ? outcome + " (" + i->display_unit + ")" : outcome;
}

}  // namespace

plot::Chart outcome_chart(const std::string& outcome, const std::vector<OutcomeRun>& runs) {
  plot::Chart c;
  double scale = 1;
  c.title = outcome;
  c.x.label = "alpha (%)";
  c.y.label = axis_label(outcome, scale);
  plot::Series seeds, mean;
  seeds.label = "seeds";
  seeds.style = plot::Style::points;
  mean.label = "mean, sd";
  mean.style = plot::Style::line_points;
  std::map<double, std::vector<double>> by_alpha;
  for (const OutcomeRun& r : runs) {
    const auto it = r.outcomes.find(outcome);
    if (it == r.outcomes.end()) continue;
    seeds.x.push_back(r.alpha);
    seeds.y.push_back(it->second / scale);
    by_alpha[r.alpha].push_back(it->second / scale);
  }
  // A margin, so that the points at alpha = 0 are not on the frame.
  const double alpha_max = by_alpha.empty() ? 0.0 : by_alpha.rbegin()->first;
  c.x.min = -std::max(0.5, 0.04 * alpha_max);
  c.x.max = alpha_max - *c.x.min;
  for (const auto& [alpha, v] : by_alpha) {
    const SeedStatistics st = seed_statistics(v);
    mean.x.push_back(alpha);
    mean.y.push_back(st.mean);
    mean.y_error.push_back(st.sd);
  }
  c.series = {seeds, mean};
  return c;
}

namespace {

// The stress-strain curve of every run, a colour per alpha.
plot::Chart curves_chart(const store::ResultsDb& db, const std::vector<OutcomeRun>& runs, const std::string& title) {
  plot::Chart c;
  c.title = title;
  c.x.label = "axial strain";
  c.y.label = "stress (MPa)";
  c.x.min = 0;
  std::map<double, int> colour;
  for (const OutcomeRun& r : runs) colour.emplace(r.alpha, static_cast<int>(colour.size()));
  std::set<double> labelled;  // one legend entry per alpha
  for (const OutcomeRun& r : runs) {
    const auto q = db.query("SELECT x, y FROM series WHERE run_id = ?1 AND name = 'stress_strain' ORDER BY idx", {r.id});
    plot::Series s;
    for (const auto& row : q.rows) {
      s.x.push_back(row[0].get<double>());
      s.y.push_back(row[1].get<double>() / 1e6);
    }
    if (s.x.empty()) continue;
    s.label = labelled.insert(r.alpha).second ? "alpha = " + format_number(r.alpha) + " %" : "";
    s.color = plot::palette(colour.at(r.alpha));
    s.width = 1.0;
    c.series.push_back(std::move(s));
  }
  return c;
}

std::string file_stem(std::string text) {
  for (char& ch : text)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_') ch = '_';
  return text;
}

}  // namespace

std::vector<std::string> write_outcome_plots(const store::ResultsDb& db, const std::optional<std::string>& campaign,
                                             const std::string& out_dir, const std::vector<plot::ImageFormat>& formats) {
  namespace fs = std::filesystem;
  const Selection selection = select_runs(db, campaign ? nlohmann::json(*campaign) : nlohmann::json(nullptr));
  std::vector<std::string> written;
  if (selection.empty()) return written;
  fs::create_directories(out_dir);
  for (const auto& [key, runs] : selection) {
    const auto& [name, scene, parameter_set] = key;
    const lab::LabTestType& test = *lab::find_lab_test(scene);
    const std::string what = test.name + ", campaign " + name + ", parameter set " + parameter_set;
    std::vector<plot::Chart> panels;
    for (const std::string& outcome : test.key_outcomes) panels.push_back(outcome_chart(outcome, runs));
    const std::string stem = file_stem(name + "_" + test.name + "_" + parameter_set);
    for (const auto f : formats) {
      const std::string outcomes = (fs::path(out_dir) / (stem + "_outcomes." + plot::to_string(f))).string();
      if (panels.size() == 1) {
        plot::Chart one = panels[0];
        one.title = test.key_outcomes[0] + " against alpha (" + what + ")";
        plot::write_chart(one, outcomes, f);
      } else {
        plot::write_chart_grid(panels, 2, "key outcomes against alpha (" + what + ")", outcomes, f);
      }
      written.push_back(outcomes);
      if (test.abscissa.name != "strain") continue;  // the curves are stress against strain
      const std::string curves = (fs::path(out_dir) / (stem + "_curves." + plot::to_string(f))).string();
      plot::write_chart(curves_chart(db, runs, "stress against strain, every run (" + what + ")"), curves, f);
      written.push_back(curves);
    }
  }
  return written;
}

}  // namespace dem::study
