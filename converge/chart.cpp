#include "converge/chart.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "common/errors.hpp"
#include "common/format.hpp"

namespace dem::converge {

namespace {

std::string num(double v) { return format_number(v, 3); }

std::string series_label(const KnobSummary& s, bool several) {
  std::string l = converge::knob_label(s.knob);
  // The range of the values run (the zero-rate limit, at 0, was not run).
  double lo = INFINITY, hi = -INFINITY;
  for (const Setting& st : s.settings)
    if (!st.extrapolated) lo = std::min(lo, st.value), hi = std::max(hi, st.value);
  if (lo <= hi) {
    l += ' ';
    l += num(lo);
    l += "..";
    l += num(hi);
  }
  if (several) {
    l += " [campaign ";
    l += std::to_string(s.campaign_id);
    l += "]";
  }
  return l;
}

// The loading controls of a summary's settings, fixed first (the order of KnobSummary::settings).
std::vector<std::string> loadings_of(const KnobSummary& s) {
  std::vector<std::string> out;
  for (const Setting& st : s.settings)
    if (!st.extrapolated && std::find(out.begin(), out.end(), st.loading) == out.end()) out.push_back(st.loading);
  return out;
}

std::string loading_label(const std::string& loading) {
  return loading == fixed_loading() ? std::string() : " [" + loading + " loading]";
}

bool several_campaigns(const std::vector<KnobSummary>& summaries, Knob k) {
  return std::count_if(summaries.begin(), summaries.end(), [k](const KnobSummary& s) { return s.knob == k; }) > 1;
}

}  // namespace

plot::Chart error_vs_cost_chart(const std::vector<KnobSummary>& summaries, double tolerance, const std::string& title) {
  plot::Chart c;
  c.title = title;
  c.x = {"run time (CPU s per run, 1 thread = wall time on an idle core)", true, {}, {}};
  c.y = {"relative error vs reference (%)", true, {}, {}};
  std::vector<CostError> points;
  double y_lo = tolerance * 100, y_hi = tolerance * 100, x_lo = INFINITY, x_hi = 0;
  int colour = 0;
  std::vector<int> reference_colour;
  for (std::size_t k = 0; k < summaries.size(); ++k) {
    const KnobSummary& s = summaries[k];
    reference_colour.push_back(colour);
    for (const std::string& loading : loadings_of(s)) {
      plot::Series ser;
      ser.label = series_label(s, several_campaigns(summaries, s.knob)) + loading_label(loading);
      ser.style = plot::Style::line_points;
      ser.color = plot::palette(colour++);
      for (const Setting& st : s.settings) {
        if (st.extrapolated || st.loading != loading) continue;
        const double t = st.run_time();
        x_lo = std::min(x_lo, t);
        x_hi = std::max(x_hi, t);
        if (st.reference) continue;
        // An error of exactly 0 (a setting that equals the reference) cannot be drawn on a log axis.
        const double e = std::max(st.error * 100, 1e-4);
        ser.x.push_back(t);
        ser.y.push_back(e);
        ser.y_error.push_back(st.error_scatter() * 100);
        points.push_back({t, e});
        y_lo = std::min(y_lo, e);
        y_hi = std::max(y_hi, e + st.error_scatter() * 100);
      }
      c.series.push_back(std::move(ser));
    }
  }
  // Fixed y bounds (decades) so the reference lines can span the plot.
  const double lo = std::pow(10.0, std::floor(std::log10(y_lo * 0.8))), hi = std::pow(10.0, std::ceil(std::log10(y_hi * 1.1)));
  c.y.min = lo;
  c.y.max = hi;
  if (x_hi > 0) {
    c.x.min = std::pow(10.0, std::floor(std::log10(x_lo * 0.8)));
    c.x.max = std::pow(10.0, std::ceil(std::log10(x_hi * 1.2)));
  }
  for (std::size_t k = 0; k < summaries.size(); ++k) {
    plot::Series ref;
    ref.color = plot::palette(reference_colour[k]);
    ref.dashed = true;
    ref.width = 1.0;
    // The zero-rate limit has no cost of its own: the line marks the slowest fixed rate then.
    const double w = summaries[k].cost_reference().run_time();
    ref.x = {w, w};
    ref.y = {lo, hi};
    if (k == 0)
      ref.label = summaries[k].reference().extrapolated
                      ? "slowest fixed rate (dashed); errors vs the zero-rate limit"
                      : "reference (error 0): dashed vertical";
    c.series.push_back(std::move(ref));
  }
  if (!points.empty()) {
    // Drawn first and wide, so the front's points show as grey halos around the knobs' points.
    plot::Series front;
    front.label = "Pareto front (grey halos)";
    front.color = plot::rgb(0x000000, 0.35);
    front.width = 4.0;
    front.style = plot::Style::line_points;
    for (std::size_t i : pareto_front(points)) {
      front.x.push_back(points[i].cost);
      front.y.push_back(points[i].error);
    }
    c.series.insert(c.series.begin(), std::move(front));
  }
  plot::Series tol;
  tol.label = "tolerance " + num(100 * tolerance) + "%";
  tol.color = plot::rgb(0x888888);
  tol.width = 1.0;
  tol.x = {c.x.min.value_or(1e-3), c.x.max.value_or(1e3)};
  tol.y = {100 * tolerance, 100 * tolerance};
  c.series.push_back(std::move(tol));
  return c;
}

plot::Chart error_vs_inertial_chart(const std::vector<KnobSummary>& summaries, double tolerance, double threshold,
                                    const std::string& title) {
  plot::Chart c;
  c.title = title;
  c.x = {"inertial number I = strain rate * d_mean * sqrt(rho / peak stress)", true, {}, {}};
  c.y = {"relative error vs slowest rate (%)", true, {}, {}};
  double y_lo = 100 * tolerance, y_hi = 100 * tolerance, x_lo = threshold, x_hi = threshold;
  for (std::size_t k = 0; k < summaries.size(); ++k) {
    const KnobSummary& s = summaries[k];
    plot::Series ser;
    ser.label = s.test + " (" + s.outcomes.front() + (s.outcomes.size() > 1 ? ", ..." : "") + ")";
    ser.style = plot::Style::line_points;
    ser.color = plot::palette(static_cast<int>(k));
    for (const Setting& st : s.settings) {
      if (st.reference || st.loading != fixed_loading() || !st.mean.count("inertial_number")) continue;
      const double I = st.mean.at("inertial_number"), e = std::max(100 * st.error, 1e-4);
      ser.x.push_back(I);
      ser.y.push_back(e);
      ser.y_error.push_back(100 * st.error_scatter());
      x_lo = std::min(x_lo, I);
      x_hi = std::max(x_hi, I);
      y_lo = std::min(y_lo, e);
      y_hi = std::max(y_hi, e + 100 * st.error_scatter());
    }
    c.series.push_back(std::move(ser));
  }
  c.x.min = std::pow(10.0, std::floor(std::log10(x_lo * 0.8)));
  c.x.max = std::pow(10.0, std::ceil(std::log10(x_hi * 1.2)));
  c.y.min = std::pow(10.0, std::floor(std::log10(y_lo * 0.8)));
  c.y.max = std::pow(10.0, std::ceil(std::log10(y_hi * 1.1)));
  plot::Series tol;
  tol.label = "tolerance " + num(100 * tolerance) + "%";
  tol.color = plot::rgb(0x888888);
  tol.width = 1.0;
  tol.x = {*c.x.min, *c.x.max};
  tol.y = {100 * tolerance, 100 * tolerance};
  c.series.push_back(std::move(tol));
  plot::Series warn;
  warn.label = "warning threshold I = " + num(threshold);
  warn.color = plot::rgb(0xcc0000);
  warn.dashed = true;
  warn.width = 1.0;
  warn.x = {threshold, threshold};
  warn.y = {*c.y.min, *c.y.max};
  c.series.push_back(std::move(warn));
  return c;
}

std::vector<plot::Chart> outcome_panels(const std::vector<KnobSummary>& summaries) {
  std::vector<plot::Chart> charts;
  for (const KnobSummary& s : summaries) {
    plot::Chart c;
    c.title = s.test + ": " + series_label(s, several_campaigns(summaries, s.knob));
    c.x = {to_string(s.knob) + (s.knob == Knob::loading_speed ? " (m/s)" : ""),
           s.knob == Knob::loading_speed || s.knob == Knob::resolution, {}, {}};
    c.y = {s.reference().extrapolated ? "outcome / zero-rate limit" : "outcome / reference value", false, {}, {}};
    const Setting& ref = s.reference();
    const bool log_x = s.knob == Knob::loading_speed || s.knob == Knob::resolution;
    const std::vector<std::string> loadings = loadings_of(s);
    for (std::size_t l = 0; l < loadings.size(); ++l)
      for (std::size_t o = 0; o < s.outcomes.size(); ++o) {
        const std::string& name = s.outcomes[o];
        plot::Series ser;
        ser.label = name + loading_label(loadings[l]);
        ser.style = plot::Style::line_points;
        ser.color = plot::palette(static_cast<int>(o));
        ser.dashed = l > 0;
        const double r = ref.mean.at(name);
        for (const Setting& st : s.settings) {
          // The zero-rate limit sits at speed 0, off a log axis; it is the 1 of the y axis.
          if (st.loading != loadings[l] || (st.extrapolated && log_x)) continue;
          ser.x.push_back(st.value);
          ser.y.push_back(st.mean.at(name) / r);
          ser.y_error.push_back(st.scatter.at(name) / std::fabs(r));
        }
        c.series.push_back(std::move(ser));
      }
    charts.push_back(std::move(c));
  }
  return charts;
}

std::vector<std::string> write_convergence_charts(const std::vector<KnobSummary>& summaries, double tolerance,
                                                  const std::string& title, const std::string& stem) {
  std::vector<std::string> paths;
  if (summaries.empty()) return paths;
  const std::filesystem::path parent = std::filesystem::path(stem).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  paths.push_back(stem + ".png");
  plot::write_chart_png(error_vs_cost_chart(summaries, tolerance, title), paths.back(), 800, 520);
  const std::vector<plot::Chart> panels = outcome_panels(summaries);
  const int columns = std::min<int>(2, static_cast<int>(panels.size()));
  paths.push_back(stem + "-values.png");
  plot::write_chart_grid_png(panels, columns, title + ": outcomes against the knob", paths.back(), 520, 340);
  return paths;
}

}  // namespace dem::converge
