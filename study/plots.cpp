#include "study/plots.hpp"
#include "study/outcome_plots.hpp"

#include "common/format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <tuple>
#include <stdexcept>

#include "common/errors.hpp"
#include "plot/chart.hpp"
#include "plot/montage.hpp"

namespace dem::study {

namespace {

struct RunRow {
  std::int64_t run_id = 0, seed = 0;
  double alpha = 0;
  std::map<std::string, double> values;  // run_summary columns
};

struct Group {
  std::map<std::string, std::string> identity;  // flattened params without alpha and seed
  std::vector<RunRow> runs;
  std::string label;
};

double number(const nlohmann::json& v) {
  if (v.is_number()) return v.get<double>();
  return std::nan("");
}

// "spec.normal_stress" -> "300000"; nested objects flattened, alpha and seed left out.
void flatten(const nlohmann::json& j, const std::string& prefix, std::map<std::string, std::string>& out) {
  for (const auto& [k, v] : j.items()) {
    const std::string name = prefix.empty() ? k : prefix + "." + k;
    if (name == "seed" || name == "spec.alpha") continue;
    if (v.is_object())
      flatten(v, name, out);
    else
      out[name] = v.dump();
  }
}

std::string short_name(const std::string& name) {
  const auto dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(dot + 1);
}

std::string number_text(double a) { return format_number(a, 10); }

struct Stat {
  double mean = 0, sd = 0;
  std::size_t n = 0;
};

Stat stat(const std::vector<double>& v) {
  Stat s;
  double sum = 0;
  for (double x : v)
    if (std::isfinite(x)) {
      sum += x;
      ++s.n;
    }
  if (s.n == 0) return {std::nan(""), 0, 0};
  s.mean = sum / static_cast<double>(s.n);
  if (s.n > 1) {
    double ss = 0;
    for (double x : v)
      if (std::isfinite(x)) ss += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(ss / static_cast<double>(s.n - 1));
  }
  return s;
}

// Mean and sd over seeds at each alpha of column `name` (scaled).
plot::Series by_alpha(const Group& g, const std::string& name, const std::string& label, double scale,
                      plot::Color color) {
  std::map<double, std::vector<double>> values;
  for (const auto& r : g.runs) {
    auto it = r.values.find(name);
    values[r.alpha].push_back(it == r.values.end() ? std::nan("") : it->second * scale);
  }
  plot::Series s;
  s.label = label;
  s.style = plot::Style::line_points;
  s.color = color;
  for (const auto& [alpha, v] : values) {
    const Stat st = stat(v);
    s.x.push_back(alpha);
    s.y.push_back(st.mean);
    s.y_error.push_back(st.sd);
  }
  return s;
}

std::string title_with(const std::string& title, const Group& g) {
  return g.label.empty() ? title : title + " (" + g.label + ")";
}

const plot::Color kStress = plot::rgb(0x000000);
const plot::Color kTensile = plot::failure_colors::tensile;
const plot::Color kCompressive = plot::failure_colors::compressive;
const plot::Color kTst = plot::failure_colors::tst;  // red, as the paper's Fig. 9
const plot::Color kCst = plot::failure_colors::cst;  // blue

// A run's curves: name -> (x in mm, y).
using Curves = std::map<std::string, std::pair<std::vector<double>, std::vector<double>>>;

// y(x) by linear interpolation inside [x.front(), x.back()], the last value past the end (a run
// stops once its stress has settled at the residual: its stress and failure counts stay there),
// NaN before the start.
double at(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (xs.empty() || x < xs.front()) return std::nan("");
  if (x >= xs.back()) return ys.back();
  const auto it = std::lower_bound(xs.begin(), xs.end(), x);
  const std::size_t j = static_cast<std::size_t>(it - xs.begin());
  if (j == 0) return ys[0];
  const double x0 = xs[j - 1], x1 = xs[j];
  return x1 > x0 ? ys[j - 1] + (ys[j] - ys[j - 1]) * (x - x0) / (x1 - x0) : ys[j];
}

// Mean, min and max over the runs at each x of a common grid up to the longest run (a run that
// stopped earlier counts with its last values).
struct Band {
  std::vector<double> x, mean, low, high;
};
Band seed_band(const std::vector<Curves>& runs, const std::string& name, double scale) {
  double x_max = 0;
  for (const auto& c : runs)
    if (auto it = c.find(name); it != c.end() && !it->second.first.empty()) x_max = std::max(x_max, it->second.first.back());
  Band b;
  if (!(x_max > 0)) return b;
  const int n = 400;
  for (int k = 0; k <= n; ++k) {
    const double x = x_max * k / n;
    double sum = 0, lo = INFINITY, hi = -INFINITY;
    int count = 0;
    for (const auto& c : runs) {
      auto it = c.find(name);
      if (it == c.end()) continue;
      const double y = at(it->second.first, it->second.second, x) * scale;
      if (!std::isfinite(y)) continue;
      sum += y;
      lo = std::min(lo, y);
      hi = std::max(hi, y);
      ++count;
    }
    b.x.push_back(x);
    b.mean.push_back(count > 0 ? sum / count : std::nan(""));
    b.low.push_back(count > 0 ? lo : std::nan(""));
    b.high.push_back(count > 0 ? hi : std::nan(""));
  }
  return b;
}

}  // namespace

PlotOutput write_study_plots(const store::ResultsDb& db, const PlotOptions& options) {
  const nlohmann::json campaign = options.campaign ? nlohmann::json(*options.campaign) : nlohmann::json(nullptr);
  const auto q = db.query(
      "SELECT s.run_id, s.campaign, s.alpha, s.seed, s.scale, s.crack_init_stress, s.peak_stress, s.residual_stress, "
      "s.failures_total, s.failures_tensile, s.failures_compressive, s.failures_tst, s.failures_cst, s.cst_ratio, "
      "r.params_json FROM run_summary s JOIN runs r ON r.run_id = s.run_id "
      "WHERE (?1 IS NULL OR s.campaign = ?1) ORDER BY s.campaign, s.alpha, s.seed, s.run_id",
      {campaign});
  // Every other test has its own figures (study/outcome_plots.hpp); the paper's need direct shear runs.
  std::vector<std::string> others = write_outcome_plots(db, options.campaign, options.out_dir, options.formats);
  if (q.rows.empty() && !others.empty()) {
    PlotOutput out;
    out.written = std::move(others);
    return out;
  }
  if (q.rows.empty())
    throw std::runtime_error("no complete direct shear runs" +
                             (options.campaign ? " in campaign '" + *options.campaign + "'" : std::string()) + " in " +
                             db.path() + ", nor runs of another lab test (run `study sweep` first)");

  // Group the runs by everything but alpha and seed.
  std::map<std::string, Group> by_identity;
  std::vector<std::string> order;
  for (const auto& row : q.rows) {
    RunRow r;
    r.run_id = row[0].get<std::int64_t>();
    r.alpha = number(row[2]);
    r.seed = row[3].is_number() ? row[3].get<std::int64_t>() : 0;
    for (std::size_t c = 5; c + 1 < q.columns.size(); ++c) r.values[q.columns[c]] = number(row[c]);
    std::map<std::string, std::string> identity;
    flatten(nlohmann::json::parse(row.back().get<std::string>()), "", identity);
    identity["campaign"] = row[1].dump();
    identity["scale"] = row[4].dump();
    const nlohmann::json key = identity;
    const std::string k = key.dump();
    if (!by_identity.count(k)) order.push_back(k);
    Group& g = by_identity[k];
    g.identity = identity;
    g.runs.push_back(r);
  }
  std::vector<Group> groups;
  for (const auto& k : order) groups.push_back(by_identity[k]);
  if (groups.size() > 1) {
    std::set<std::string> differing;
    for (const auto& [name, value] : groups[0].identity)
      for (const auto& g : groups)
        if (!g.identity.count(name) || g.identity.at(name) != value) differing.insert(name);
    for (const auto& g : groups)
      for (const auto& [name, value] : g.identity)
        if (!groups[0].identity.count(name)) differing.insert(name);
    for (auto& g : groups) {
      std::string label;
      for (const auto& name : differing) {
        std::string v = "-";
        if (g.identity.count(name)) {
          const nlohmann::json value = nlohmann::json::parse(g.identity.at(name));
          if (value.is_string()) v = value.get<std::string>();
          else if (value.is_number()) v = number_text(value.get<double>());
          else v = value.dump();
        }
        label += (label.empty() ? "" : ", ") + short_name(name) + "=" + v;
      }
      g.label = label;
    }
  }

  namespace fs = std::filesystem;
  // Artifacts are stored relative to the database's folder (runs/lab_record.hpp), so a moved
  // results folder still finds them.
  const auto resolve = [&](const std::string& stored) {
    const fs::path p = stored;
    return (p.is_relative() ? fs::path(db.path()).parent_path() / p : p).lexically_normal();
  };
  fs::create_directories(options.out_dir);
  PlotOutput out;
  out.written = std::move(others);  // first: the figures of the other tests
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const Group& g = groups[gi];
    out.groups.push_back({g.label, g.runs.size()});
    const std::string suffix = groups.size() > 1 ? "_" + std::to_string(gi + 1) : "";
    const auto path = [&](const std::string& stem, plot::ImageFormat f) {
      return (fs::path(options.out_dir) / (stem + suffix + "." + plot::to_string(f))).string();
    };
    const auto write_all = [&](const plot::Chart& chart, const std::string& stem) {
      for (const auto f : options.formats) {
        plot::write_chart(chart, path(stem, f), f);
        out.written.push_back(path(stem, f));
      }
    };

    // Fig. 4: one panel per alpha, the mean over its seeds (the stress with its min-max band).
    std::map<double, std::vector<const RunRow*>> by_alpha_runs;
    for (const auto& r : g.runs) by_alpha_runs[r.alpha].push_back(&r);
    std::vector<plot::Chart> panels;
    std::vector<std::string> panel_runs;  // which runs each panel shows
    char letter = 'a';
    for (const auto& [alpha, rs] : by_alpha_runs) {
      std::vector<Curves> curves;
      std::vector<std::int64_t> seeds;
      for (const RunRow* r : rs) {
        const auto s = db.query(
            "SELECT name, x, y FROM series WHERE run_id = ?1 AND name IN ('shear_stress', 'failures_tensile', "
            "'failures_compressive', 'failures_tst', 'failures_cst') ORDER BY name, idx",
            {r->run_id});
        Curves c;
        for (const auto& row : s.rows) {
          auto& [xs, ys] = c[row[0].get<std::string>()];
          xs.push_back(number(row[1]) * 1e3);
          ys.push_back(number(row[2]));
        }
        curves.push_back(std::move(c));
        seeds.push_back(r->seed);
      }
      std::sort(seeds.begin(), seeds.end());
      plot::Chart c;
      const std::string runs_text = rs.size() == 1 ? "run " + std::to_string(rs.front()->run_id) + ", seed " +
                                                         std::to_string(rs.front()->seed)
                                                   : std::to_string(rs.size()) + " seeds: mean, band min-max";
      c.title = std::string("(") + letter++ + ") alpha = " + number_text(alpha) + " % (" + runs_text + ")";
      panel_runs.push_back(runs_text);
      c.x.label = "shear displacement (mm)";
      c.y.label = "shear stress (MPa)";
      c.y2.label = "cumulative bond failures";
      c.x.min = 0;
      c.y.min = 0;
      c.y2.min = 0;
      const std::pair<const char*, std::pair<const char*, plot::Color>> failures[] = {
          {"failures_tst", {"TST", kTst}},
          {"failures_cst", {"CST", kCst}},
          {"failures_tensile", {"tensile", kTensile}},
          {"failures_compressive", {"compressive", kCompressive}}};
      if (const Band b = seed_band(curves, "shear_stress", 1e-6); !b.x.empty()) {
        plot::Series st;
        st.x = b.x;
        st.y = b.mean;
        if (rs.size() > 1) {
          st.band_low = b.low;
          st.band_high = b.high;
        }
        st.label = "shear stress";
        st.color = kStress;
        st.width = 2.0;
        c.series.push_back(st);
      }
      for (const auto& [name, look] : failures) {
        const Band b = seed_band(curves, name, 1.0);
        if (b.x.empty()) continue;
        plot::Series fs_;
        fs_.x = b.x;
        fs_.y = b.mean;
        fs_.label = look.first;
        fs_.color = look.second;
        fs_.right_axis = true;
        fs_.dashed = true;
        c.series.push_back(fs_);
      }
      panels.push_back(c);
    }
    const std::string fig4 = "fig4_shear_stress_failures";
    const std::string fig4_title =
        title_with("Fig. 4: shear stress and bond failures against shear displacement", g);
    for (const auto f : options.formats) {
      if (panels.size() == 1) {
        plot::Chart one = panels[0];
        one.title = title_with("Fig. 4: alpha = " + number_text(by_alpha_runs.begin()->first) + " %", g) + " (" +
                    panel_runs[0] + ")";
        plot::write_chart(one, path(fig4, f), f);
      } else {
        plot::write_chart_grid(panels, 2, fig4_title, path(fig4, f), f);
      }
      out.written.push_back(path(fig4, f));
    }

    // Against alpha: a margin so that the points at alpha = 0 are not on the frame.
    double alpha_max = 0;
    for (const auto& r : g.runs) alpha_max = std::max(alpha_max, r.alpha);
    const double margin = std::max(0.5, 0.04 * alpha_max);
    const auto alpha_axis = [&](plot::Chart& c) {
      c.x.label = "alpha (%)";
      c.x.min = -margin;
      c.x.max = alpha_max + margin;
    };

    // Fig. 5: crack initiation and peak shear stress against alpha.
    plot::Chart f5;
    f5.title = title_with("Fig. 5: shear loading capacity against alpha (mean and sd over seeds)", g);
    alpha_axis(f5);
    f5.y.label = "shear stress (MPa)";
    f5.y.min = 0;
    f5.series.push_back(by_alpha(g, "peak_stress", "peak shear stress", 1e-6, plot::palette(0)));
    f5.series.push_back(by_alpha(g, "crack_init_stress", "crack initiation stress", 1e-6, plot::palette(1)));
    f5.series.push_back(by_alpha(g, "residual_stress", "residual shear stress", 1e-6, plot::palette(2)));
    f5.series.back().dashed = true;
    write_all(f5, "fig5_strength_vs_alpha");

    // Failure counts by type against alpha.
    plot::Chart fc;
    fc.title = title_with("Bond failures by type at the end of the test against alpha", g);
    alpha_axis(fc);
    fc.y.label = "bond failures";
    fc.y.min = 0;
    fc.series.push_back(by_alpha(g, "failures_tst", "TST", 1, kTst));
    fc.series.push_back(by_alpha(g, "failures_cst", "CST", 1, kCst));
    fc.series.push_back(by_alpha(g, "failures_tensile", "tensile", 1, kTensile));
    fc.series.push_back(by_alpha(g, "failures_compressive", "compressive", 1, kCompressive));
    fc.series.push_back(by_alpha(g, "failures_total", "total", 1, kStress));
    fc.series.back().dashed = true;
    write_all(fc, "failures_vs_alpha");

    // CST ratio against alpha.
    plot::Chart cr;
    cr.title = title_with("CST share of the bond failures against alpha", g);
    alpha_axis(cr);
    cr.y.label = "CST / total failures";
    cr.y.min = 0;
    cr.series.push_back(by_alpha(g, "cst_ratio", "CST ratio", 1, kCst));
    cr.legend = false;
    write_all(cr, "cst_ratio_vs_alpha");

    // Figs. 6-9: the engine's end-of-test picture of one field side by side across alpha (the
    // lowest seed of each alpha), where the runs wrote them (sweep --fields).
    std::map<double, const RunRow*> lowest;
    for (const auto& r : g.runs)
      if (!lowest.count(r.alpha) || r.seed < lowest[r.alpha]->seed) lowest[r.alpha] = &r;
    std::map<std::int64_t, std::vector<fs::path>> files;  // run -> its artifacts
    for (const auto& [alpha, r] : lowest)
      for (const auto& row : db.query("SELECT path FROM artifacts WHERE run_id = ?1", {r->run_id}).rows)
        files[r->run_id].push_back(resolve(row[0].get<std::string>()));
    const std::tuple<const char*, const char*, const char*> fields[] = {
        {"fig6_force_chains", "force_chains", "Fig. 6: force chains"},
        {"fig7_principal_stress", "principal_stress", "Fig. 7: principal stresses"},
        {"fig8_bonds", "bonds", "Fig. 8: intact and broken bonds"},
        {"fig9_breakages", "breakages", "Fig. 9: bond breakages by type"}};
    for (const auto& [stem, name, title] : fields) {
      std::vector<plot::MontagePanel> montage;
      char panel = 'a';
      for (const auto& [alpha, r] : lowest) {
        const std::string file = std::string("end_") + name + ".png";
        for (const fs::path& f : files[r->run_id]) {
          std::error_code ec;
          if (f.filename() != file || !fs::exists(f, ec)) continue;
          montage.push_back({std::string("(") + panel++ + ") alpha = " + number_text(alpha) + " % (run " +
                                 std::to_string(r->run_id) + ", seed " + std::to_string(r->seed) + ")",
                             f.string()});
          break;
        }
      }
      if (montage.empty()) continue;
      const int columns = montage.size() <= 3 ? static_cast<int>(montage.size()) : 2;
      for (const auto f : options.formats) {
        plot::write_montage(montage, columns, title_with(std::string(title) + " at the end of the test", g), path(stem, f),
                            f);
        out.written.push_back(path(stem, f));
      }
    }
  }

  // The engine's field pictures (Figs. 6-9) of the same runs.
  const auto a = db.query(
      "SELECT a.run_id, r.alpha, r.seed, a.label, a.kind, a.path FROM artifacts a "
      "JOIN runs r ON r.run_id = a.run_id JOIN campaigns c ON c.campaign_id = r.campaign_id "
      "WHERE r.state = 'complete' AND r.scene = 'direct_shear' AND (?1 IS NULL OR c.name = ?1) "
      "ORDER BY r.alpha, r.seed, a.run_id, a.label",
      {campaign});
  for (const auto& row : a.rows) {
    FieldPicture f;
    f.run_id = row[0].get<std::int64_t>();
    f.alpha = number(row[1]);
    f.seed = row[2].is_number() ? row[2].get<std::int64_t>() : 0;
    f.label = row[3].get<std::string>();
    f.kind = row[4].get<std::string>();
    // Stored relative to the database's folder (runs/lab_record.hpp), so a moved results folder
    // still finds them.
    f.path = resolve(row[5].get<std::string>()).string();
    std::error_code ec;
    f.exists = fs::exists(f.path, ec);
    out.field_pictures.push_back(f);
  }
  return out;
}

}  // namespace dem::study
