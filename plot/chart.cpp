#include "plot/chart.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "plot/clip.hpp"

namespace dem::plot {
namespace {

constexpr Color kInk = rgb(0x222222);
constexpr Color kFrame = rgb(0x333333);
constexpr Color kGrid = rgb(0xe6e6e6);

// Text and tick sizes grow gently with the panel so large exports stay legible.
struct Sizes {
  double s, tick_font, label_font, title_font, legend_font, tick_len, pad;
};

Sizes sizes_for(const Rect& panel) {
  const double s = std::clamp(std::sqrt(panel.w * panel.h / (900.0 * 600.0)), 0.9, 1.6);
  return {s, 12 * s, 14 * s, 16 * s, 12 * s, 5 * s, 12 * s};
}

struct AxisPlan {
  AxisRange range;
  std::vector<double> ticks;
  std::vector<std::string> labels;
};

AxisPlan plan_axis(const Axis& a, const std::vector<double>& values) {
  AxisPlan p;
  p.range = auto_range(values, a.log, a.min, a.max);
  p.ticks = nice_ticks(p.range);
  p.labels = tick_labels(p.range, p.ticks);
  return p;
}

// Tick labels of the form "10^k" are drawn as 10 with a raised, smaller exponent.
struct Power {
  std::string base, exponent;
};
std::optional<Power> as_power(const std::string& label) {
  if (label.rfind("10^", 0) != 0) return std::nullopt;
  std::string e = label.substr(3);
  if (!e.empty() && e[0] == '-') e = "\u2212" + e.substr(1);  // a real minus sign
  return Power{"10", e};
}

double label_width(cairo_t* cr, const std::string& label) {
  const auto p = as_power(label);
  if (!p) return text_width(cr, label);
  const double size = font_size(cr);
  const double base = text_width(cr, p->base);
  cairo_set_font_size(cr, 0.72 * size);
  const double exp = text_width(cr, p->exponent);
  cairo_set_font_size(cr, size);
  return base + 1 + exp;
}

void draw_label(cairo_t* cr, const std::string& label, double x, double y, double ax, double ay) {
  const auto p = as_power(label);
  if (!p) {
    draw_text(cr, label, x, y, ax, ay);
    return;
  }
  const double size = font_size(cr);
  const double w = label_width(cr, label), cap = cap_height(cr);
  const double left = x - ax * w, baseline = y + (1 - ay) * cap;
  draw_text(cr, p->base, left, baseline, 0, 1);
  const double bw = text_width(cr, p->base);
  cairo_set_font_size(cr, 0.72 * size);
  draw_text(cr, p->exponent, left + bw + 1, baseline - 0.55 * cap, 0, 1);
  cairo_set_font_size(cr, size);
}

struct Layout {
  Sizes z;
  Rect panel, plot;
  bool legend_below = false;
  double legend_strip_y = 0;
  AxisPlan x, y, y2;
  bool y2_on = false;
};

void validate(const Chart& c) {
  for (const Series& s : c.series) {
    if (s.x.size() != s.y.size())
      throw std::runtime_error("plot: series '" + s.label + "' has " + std::to_string(s.x.size()) + " x but " +
                               std::to_string(s.y.size()) + " y values");
    if (s.band_low.size() != s.band_high.size() || (!s.band_low.empty() && s.band_low.size() != s.y.size()))
      throw std::runtime_error("plot: series '" + s.label + "' has a band of " + std::to_string(s.band_low.size()) +
                               " low and " + std::to_string(s.band_high.size()) + " high values for " +
                               std::to_string(s.y.size()) + " points");
    if (!s.y_error.empty() && s.y_error.size() != s.y.size())
      throw std::runtime_error("plot: series '" + s.label + "' has " + std::to_string(s.y_error.size()) +
                               " error bars for " + std::to_string(s.y.size()) + " points");
  }
}

Color series_color(const Chart& c, std::size_t i) { return c.series[i].color.value_or(palette(static_cast<int>(i))); }

double max_width(cairo_t* cr, const std::vector<std::string>& labels) {
  double w = 0;
  for (const auto& l : labels) w = std::max(w, label_width(cr, l));
  return w;
}

// The legend's entries (series with a label) and their sizes.
struct LegendPlan {
  std::vector<std::size_t> rows;  // series indices
  double pad = 0, sample = 0, gap = 0, row_h = 0, label_w = 0;
  std::vector<double> widths;  // of each entry in a horizontal strip
  double box_w() const { return pad + sample + gap + label_w + pad; }
  double box_h() const { return 0.6 * pad * 2 + row_h * static_cast<double>(rows.size()); }
};

LegendPlan plan_legend(cairo_t* cr, const Chart& c, const Sizes& z);

// Rows of a horizontal legend strip `width` wide: the entries' indices into LegendPlan::rows.
std::vector<std::vector<std::size_t>> strip_rows(const LegendPlan& lp, double width) {
  std::vector<std::vector<std::size_t>> out;
  double x = 0;
  for (std::size_t k = 0; k < lp.rows.size(); ++k) {
    if (out.empty() || (x + lp.widths[k] > width && !out.back().empty())) {
      out.emplace_back();
      x = 0;
    }
    out.back().push_back(k);
    x += lp.widths[k];
  }
  return out;
}

// below: the legend goes in a strip under the x axis label, outside the plot area.
Layout make_layout(cairo_t* cr, const Chart& c, const Rect& panel, bool legend_below = false) {
  validate(c);
  Layout L;
  L.panel = panel;
  L.z = sizes_for(panel);
  const Sizes& z = L.z;
  L.y2_on = std::any_of(c.series.begin(), c.series.end(), [](const Series& s) { return s.right_axis; });

  std::vector<double> xs, ys, y2s;
  for (const Series& s : c.series) {
    xs.insert(xs.end(), s.x.begin(), s.x.end());
    auto& ys_of = s.right_axis ? y2s : ys;
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      ys_of.push_back(s.y[i]);
      if (!s.y_error.empty()) {
        ys_of.push_back(s.y[i] + std::abs(s.y_error[i]));
        ys_of.push_back(s.y[i] - std::abs(s.y_error[i]));
      }
      if (!s.band_low.empty()) {
        ys_of.push_back(s.band_low[i]);
        ys_of.push_back(s.band_high[i]);
      }
    }
  }
  L.x = plan_axis(c.x, xs);
  L.y = plan_axis(c.y, ys);
  if (L.y2_on) L.y2 = plan_axis(c.y2, y2s);

  set_font(cr, z.label_font);
  const double label_cap = cap_height(cr);
  set_font(cr, z.title_font, true);
  const double title_cap = cap_height(cr);
  set_font(cr, z.tick_font);
  const double tick_cap = cap_height(cr);

  const double top = z.pad + (c.title.empty() ? 0.5 * tick_cap : title_cap + 14 * z.s);
  const double left = z.pad + (c.y.label.empty() ? 0 : label_cap + 10 * z.s) + max_width(cr, L.y.labels) +
                      4 * z.s + z.tick_len;
  double right = std::max(1.5 * z.pad, L.x.labels.empty() ? 0 : 0.5 * label_width(cr, L.x.labels.back()) + 4);
  if (L.y2_on)
    right = z.pad + (c.y2.label.empty() ? 0 : label_cap + 10 * z.s) + max_width(cr, L.y2.labels) + 4 * z.s +
            z.tick_len;
  double bottom = z.pad + z.tick_len + 4 * z.s + tick_cap +
                  (c.x.label.empty() ? 0 : 12 * z.s + label_cap + 0.25 * z.label_font);
  L.legend_below = legend_below;
  if (legend_below) {
    const LegendPlan lp = plan_legend(cr, c, z);
    L.legend_strip_y = bottom - z.pad + 6 * z.s;  // from the plot's bottom
    bottom += 6 * z.s + lp.row_h * static_cast<double>(strip_rows(lp, panel.w - 2 * z.pad).size());
  }

  // Whole pixels, so the 1 px frame and grid lines stay crisp.
  L.plot.x = std::round(panel.x + left);
  L.plot.y = std::round(panel.y + top);
  L.plot.w = std::max(10.0, std::round(panel.w - left - right));
  L.plot.h = std::max(10.0, std::round(panel.h - top - bottom));
  return L;
}

double px_x(const Layout& L, double v) { return to_pixel(v, L.x.range, L.plot.x, L.plot.right()); }
double px_y(const AxisPlan& a, const Layout& L, double v) { return to_pixel(v, a.range, L.plot.bottom(), L.plot.y); }

// Every n-th label, so neighbours never overlap.
int label_stride(const std::vector<double>& pixels, double label_extent) {
  if (pixels.size() < 2) return 1;
  double spacing = 1e300;
  for (std::size_t i = 1; i < pixels.size(); ++i) spacing = std::min(spacing, std::abs(pixels[i] - pixels[i - 1]));
  if (spacing <= 0) return 1;
  return std::max(1, static_cast<int>(std::ceil(label_extent / spacing)));
}

// Unlabelled 2..9 x 10^k marks between the decades of a log axis (not when too dense).
std::vector<double> log_minor_ticks(const AxisRange& r) {
  std::vector<double> out;
  if (!r.log || r.lo <= 0 || std::log10(r.hi / r.lo) > 8) return out;
  for (int e = static_cast<int>(std::floor(std::log10(r.lo))); e <= static_cast<int>(std::ceil(std::log10(r.hi))); ++e)
    for (int m = 2; m <= 9; ++m) {
      const double v = m * std::pow(10.0, e);
      if (v > r.lo && v < r.hi) out.push_back(v);
    }
  return out;
}

void set_dash(cairo_t* cr, const Series& s) {
  if (!s.dashed) {
    cairo_set_dash(cr, nullptr, 0, 0);
    return;
  }
  const double d[2] = {std::max(4.0, 4.0 * s.width), std::max(3.0, 2.5 * s.width)};
  cairo_set_dash(cr, d, 2, 0);
}

double marker_radius(const Series& s) { return std::max(2.5, 1.6 * s.width); }

void draw_series(cairo_t* cr, const Layout& L, const Series& s, const Color& col) {
  const AxisPlan& ya = s.right_axis ? L.y2 : L.y;
  // Generous bounds for coordinates handed to Cairo; the plot-area clip does the visible cut.
  const Rect guard{L.plot.x - 50, L.plot.y - 50, L.plot.w + 100, L.plot.h + 100};
  auto inside = [&guard](double x, double y) {
    return x >= guard.x && x <= guard.right() && y >= guard.y && y <= guard.bottom();
  };
  const std::size_t n = s.x.size();

  // The band: a translucent polygon along the high values and back along the low ones, one per
  // stretch of finite values.
  if (!s.band_low.empty()) {
    set_color(cr, with_alpha(col, 0.22));
    std::size_t k = 0;
    while (k < n) {
      const auto finite = [&](std::size_t i) {
        return std::isfinite(px_x(L, s.x[i])) && std::isfinite(px_y(ya, L, s.band_low[i])) &&
               std::isfinite(px_y(ya, L, s.band_high[i]));
      };
      while (k < n && !finite(k)) ++k;
      std::size_t e = k;
      while (e < n && finite(e)) ++e;
      if (e > k + 1) {
        for (std::size_t i = k; i < e; ++i) {
          const double x = std::clamp(px_x(L, s.x[i]), guard.x, guard.right());
          const double y = std::clamp(px_y(ya, L, s.band_high[i]), guard.y, guard.bottom());
          i == k ? cairo_move_to(cr, x, y) : cairo_line_to(cr, x, y);
        }
        for (std::size_t i = e; i-- > k;)
          cairo_line_to(cr, std::clamp(px_x(L, s.x[i]), guard.x, guard.right()),
                        std::clamp(px_y(ya, L, s.band_low[i]), guard.y, guard.bottom()));
        cairo_close_path(cr);
        cairo_fill(cr);
      }
      k = e;
    }
  }

  if (!s.y_error.empty()) {
    set_color(cr, col);
    cairo_set_line_width(cr, std::clamp(0.7 * s.width, 0.8, 1.5));
    cairo_set_dash(cr, nullptr, 0, 0);
    const double cap = 3.0 + 0.5 * s.width;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = px_x(L, s.x[i]), e = std::abs(s.y_error[i]);
      if (!std::isfinite(x) || !std::isfinite(s.y[i]) || !std::isfinite(e) || e == 0) continue;
      double top = px_y(ya, L, s.y[i] + e), bot = px_y(ya, L, s.y[i] - e);
      if (!std::isfinite(top)) continue;
      const bool bot_cut = !std::isfinite(bot);  // y - e <= 0 on a log axis: run off the bottom
      if (bot_cut) bot = guard.bottom();
      double x0 = x, y0 = bot, x1 = x, y1 = top;
      if (!clip_segment(x0, y0, x1, y1, guard)) continue;
      cairo_move_to(cr, x0, y0);
      cairo_line_to(cr, x1, y1);
      if (inside(x, top)) {
        cairo_move_to(cr, x - cap, top);
        cairo_line_to(cr, x + cap, top);
      }
      if (!bot_cut && inside(x, bot)) {
        cairo_move_to(cr, x - cap, bot);
        cairo_line_to(cr, x + cap, bot);
      }
    }
    cairo_stroke(cr);
  }

  if (s.style != Style::points && s.width > 0) {
    set_color(cr, col);
    cairo_set_line_width(cr, s.width);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr, s.dashed ? CAIRO_LINE_CAP_BUTT : CAIRO_LINE_CAP_ROUND);
    set_dash(cr, s);
    bool have_prev = false, pen = false;
    double prev_x = 0, prev_y = 0, pen_x = 0, pen_y = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = px_x(L, s.x[i]), y = px_y(ya, L, s.y[i]);
      if (!std::isfinite(x) || !std::isfinite(y)) {  // a gap in the data breaks the line
        have_prev = pen = false;
        continue;
      }
      if (have_prev) {
        double x0 = prev_x, y0 = prev_y, x1 = x, y1 = y;
        if (clip_segment(x0, y0, x1, y1, guard)) {
          if (!pen || x0 != pen_x || y0 != pen_y) cairo_move_to(cr, x0, y0);
          cairo_line_to(cr, x1, y1);
          pen = true;
          pen_x = x1;
          pen_y = y1;
        } else {
          pen = false;
        }
      }
      prev_x = x;
      prev_y = y;
      have_prev = true;
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }

  if (s.style != Style::line) {
    const double r = marker_radius(s);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = px_x(L, s.x[i]), y = px_y(ya, L, s.y[i]);
      if (!std::isfinite(x) || !std::isfinite(y) || !inside(x, y)) continue;
      cairo_new_sub_path(cr);
      cairo_arc(cr, x, y, r, 0, 2 * std::numbers::pi);
    }
    set_color(cr, col);
    cairo_fill_preserve(cr);
    // A thin white rim keeps overlapping markers apart.
    cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
    cairo_set_line_width(cr, 0.8);
    cairo_stroke(cr);
  }
}

void draw_grid(cairo_t* cr, const Layout& L, const Chart& c) {
  const bool left_used = std::any_of(c.series.begin(), c.series.end(), [](const Series& s) { return !s.right_axis; });
  const AxisPlan& ya = (L.y2_on && !left_used) ? L.y2 : L.y;
  set_color(cr, kGrid);
  cairo_set_line_width(cr, 1.0);
  for (double t : L.x.ticks) {
    const double x = std::round(px_x(L, t)) + 0.5;
    if (x <= L.plot.x + 1 || x >= L.plot.right() - 1) continue;
    cairo_move_to(cr, x, L.plot.y);
    cairo_line_to(cr, x, L.plot.bottom());
  }
  for (double t : ya.ticks) {
    const double y = std::round(px_y(ya, L, t)) + 0.5;
    if (y <= L.plot.y + 1 || y >= L.plot.bottom() - 1) continue;
    cairo_move_to(cr, L.plot.x, y);
    cairo_line_to(cr, L.plot.right(), y);
  }
  cairo_stroke(cr);
}

// A single colour shared by all series on one side, used to tie the axis label to its curves
// when there are two y axes.
std::optional<Color> side_color(const Chart& c, bool right) {
  std::optional<Color> common;
  for (std::size_t i = 0; i < c.series.size(); ++i) {
    if (c.series[i].right_axis != right) continue;
    const Color col = series_color(c, i);
    if (!common) {
      common = col;
    } else if (common->r != col.r || common->g != col.g || common->b != col.b) {
      return std::nullopt;
    }
  }
  return common;
}

void draw_axes(cairo_t* cr, const Layout& L, const Chart& c) {
  const Sizes& z = L.z;
  const Rect& p = L.plot;
  set_color(cr, kFrame);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, p.x + 0.5, p.y + 0.5, p.w - 1, p.h - 1);
  cairo_stroke(cr);

  set_font(cr, z.tick_font);
  const double cap = cap_height(cr);
  const double gap = 4 * z.s;

  // x axis
  std::vector<double> xp;
  for (double t : L.x.ticks) xp.push_back(px_x(L, t));
  for (double x : xp) {
    cairo_move_to(cr, std::round(x) + 0.5, p.bottom());
    cairo_line_to(cr, std::round(x) + 0.5, p.bottom() + z.tick_len);
  }
  for (double t : log_minor_ticks(L.x.range)) {
    const double x = std::round(px_x(L, t)) + 0.5;
    cairo_move_to(cr, x, p.bottom());
    cairo_line_to(cr, x, p.bottom() + 0.5 * z.tick_len);
  }
  cairo_stroke(cr);
  const int xs = label_stride(xp, max_width(cr, L.x.labels) + 10 * z.s);
  for (std::size_t i = 0; i < xp.size(); i += xs) draw_label(cr, L.x.labels[i], xp[i], p.bottom() + z.tick_len + gap, 0.5, 0);

  // y axes
  auto y_axis = [&](const AxisPlan& a, bool right) {
    const double edge = right ? p.right() : p.x;
    const double dir = right ? 1.0 : -1.0;
    std::vector<double> yp;
    for (double t : a.ticks) yp.push_back(px_y(a, L, t));
    set_color(cr, kFrame);
    for (double y : yp) {
      cairo_move_to(cr, edge, std::round(y) + 0.5);
      cairo_line_to(cr, edge + dir * z.tick_len, std::round(y) + 0.5);
    }
    for (double t : log_minor_ticks(a.range)) {
      const double y = std::round(px_y(a, L, t)) + 0.5;
      cairo_move_to(cr, edge, y);
      cairo_line_to(cr, edge + dir * 0.5 * z.tick_len, y);
    }
    cairo_stroke(cr);
    const int ys = label_stride(yp, 2.2 * cap);
    for (std::size_t i = 0; i < yp.size(); i += ys)
      draw_label(cr, a.labels[i], edge + dir * (z.tick_len + gap), yp[i], right ? 0.0 : 1.0, 0.5);
  };
  y_axis(L.y, false);
  if (L.y2_on) y_axis(L.y2, true);

  // Axis labels and title.
  set_font(cr, z.label_font);
  const double mid_x = p.x + 0.5 * p.w, mid_y = p.y + 0.5 * p.h;
  set_color(cr, kInk);
  if (!c.x.label.empty()) {
    const double y = p.bottom() + z.tick_len + gap + cap + 12 * z.s;
    draw_text(cr, c.x.label, mid_x, y, 0.5, 0);
  }
  const std::optional<Color> lc = L.y2_on ? side_color(c, false) : std::nullopt;
  const std::optional<Color> rc = L.y2_on ? side_color(c, true) : std::nullopt;
  // Measured like make_layout, so the labels sit just outside the widest tick label.
  set_font(cr, z.tick_font);
  const double wl = max_width(cr, L.y.labels), wr = L.y2_on ? max_width(cr, L.y2.labels) : 0;
  set_font(cr, z.label_font);
  const double lcap = cap_height(cr);
  if (!c.y.label.empty()) {
    set_color(cr, lc.value_or(kInk));
    draw_text(cr, c.y.label, p.x - z.tick_len - gap - wl - 10 * z.s - lcap, mid_y, 0.5, 0, -std::numbers::pi / 2);
  }
  if (L.y2_on && !c.y2.label.empty()) {
    set_color(cr, rc.value_or(kInk));
    draw_text(cr, c.y2.label, p.right() + z.tick_len + gap + wr + 10 * z.s + lcap, mid_y, 0.5, 1,
              -std::numbers::pi / 2);
  }
  if (!c.title.empty()) {
    set_font(cr, z.title_font, true);
    set_color(cr, kInk);
    // Never cut by the panel: shrunk to fit and centred on the panel if the plot's centre
    // would push it over an edge.
    const double room = L.panel.w - 2 * z.pad;
    fit_font(cr, c.title, room, 0.6 * z.title_font);
    const double half = 0.5 * std::min(room, text_width(cr, c.title));
    const double cx = std::clamp(mid_x, L.panel.x + z.pad + half, L.panel.right() - z.pad - half);
    draw_text(cr, c.title, cx, p.y - 14 * z.s, 0.5, 1);
  }
}

void rounded_rect(cairo_t* cr, double x, double y, double w, double h, double r) {
  cairo_new_sub_path(cr);
  cairo_arc(cr, x + w - r, y + r, r, -std::numbers::pi / 2, 0);
  cairo_arc(cr, x + w - r, y + h - r, r, 0, std::numbers::pi / 2);
  cairo_arc(cr, x + r, y + h - r, r, std::numbers::pi / 2, std::numbers::pi);
  cairo_arc(cr, x + r, y + r, r, std::numbers::pi, 1.5 * std::numbers::pi);
  cairo_close_path(cr);
}

// Points along every drawn series, at most a few pixels apart, for placing the legend.
std::vector<std::pair<double, double>> data_samples(const Layout& L, const Chart& c) {
  std::vector<std::pair<double, double>> out;
  for (const Series& s : c.series) {
    const AxisPlan& ya = s.right_axis ? L.y2 : L.y;
    bool have_prev = false;
    double px = 0, py = 0;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const double x = px_x(L, s.x[i]), y = px_y(ya, L, s.y[i]);
      if (!std::isfinite(x) || !std::isfinite(y)) {
        have_prev = false;
        continue;
      }
      out.emplace_back(x, y);
      if (!s.y_error.empty() && std::isfinite(s.y_error[i])) {
        const double e = std::abs(s.y_error[i]);
        for (double v : {s.y[i] + e, s.y[i] - e})
          if (const double q = px_y(ya, L, v); std::isfinite(q)) out.emplace_back(x, q);
      }
      if (have_prev && s.style != Style::points) {
        double x0 = px, y0 = py, x1 = x, y1 = y;
        if (clip_segment(x0, y0, x1, y1, L.plot)) {
          const int n = std::min(2000, static_cast<int>(std::hypot(x1 - x0, y1 - y0) / 4));
          for (int k = 1; k < n; ++k) out.emplace_back(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n);
        }
      }
      px = x;
      py = y;
      have_prev = true;
    }
  }
  return out;
}

LegendPlan plan_legend(cairo_t* cr, const Chart& c, const Sizes& z) {
  LegendPlan lp;
  for (std::size_t i = 0; i < c.series.size(); ++i)
    if (!c.series[i].label.empty()) lp.rows.push_back(i);
  set_font(cr, z.legend_font);
  const double cap = cap_height(cr);
  double marker = 0;
  for (std::size_t i : lp.rows) {
    lp.label_w = std::max(lp.label_w, text_width(cr, c.series[i].label));
    if (c.series[i].style != Style::line) marker = std::max(marker, 2 * marker_radius(c.series[i]));
  }
  lp.pad = 8 * z.s;
  lp.sample = 28 * z.s;
  lp.gap = 8 * z.s;
  lp.row_h = std::max(1.9 * cap, marker + 4);
  for (std::size_t i : lp.rows) lp.widths.push_back(lp.sample + lp.gap + text_width(cr, c.series[i].label) + 3 * lp.pad);
  return lp;
}

// Where the legend box goes inside the plot area: the corner hiding the fewest data samples
// (top-right first); `hidden` is how many it hides there.
struct Corner {
  double x = 0, y = 0;
  std::size_t hidden = 0;
};
Corner best_corner(const Layout& L, const Chart& c, const LegendPlan& lp) {
  const double w = lp.box_w(), h = lp.box_h(), inset = 10 * L.z.s;
  const double x = L.plot.right() - inset - w, y = L.plot.y + inset;
  const std::vector<std::pair<double, double>> corners = {
      {x, y}, {L.plot.x + inset, y}, {x, L.plot.bottom() - inset - h}, {L.plot.x + inset, L.plot.bottom() - inset - h}};
  const auto samples = data_samples(L, c);
  Corner best{x, y, std::numeric_limits<std::size_t>::max()};
  for (const auto& [cx, cy] : corners) {
    const Rect box{cx - 3, cy - 3, w + 6, h + 6};
    const auto hidden = static_cast<std::size_t>(std::count_if(samples.begin(), samples.end(), [&box](const auto& q) {
      return q.first >= box.x && q.first <= box.right() && q.second >= box.y && q.second <= box.bottom();
    }));
    if (hidden < best.hidden) best = {cx, cy, hidden};
    if (hidden == 0) break;
  }
  return best;
}

bool has_legend(const Chart& c) {
  return c.legend && std::any_of(c.series.begin(), c.series.end(), [](const Series& s) { return !s.label.empty(); });
}

void draw_legend_entry(cairo_t* cr, const Chart& c, const LegendPlan& lp, std::size_t row, double x, double cy) {
  const Series& s = c.series[lp.rows[row]];
  const Color col = series_color(c, lp.rows[row]);
  if (!s.band_low.empty()) {
    set_color(cr, with_alpha(col, 0.22));
    cairo_rectangle(cr, x, cy - 0.32 * lp.row_h, lp.sample, 0.64 * lp.row_h);
    cairo_fill(cr);
  }
  set_color(cr, col);
  if (s.style != Style::points && s.width > 0) {
    cairo_set_line_width(cr, s.width);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    set_dash(cr, s);
    cairo_move_to(cr, x, cy);
    cairo_line_to(cr, x + lp.sample, cy);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }
  if (s.style != Style::line) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, x + 0.5 * lp.sample, cy, marker_radius(s), 0, 2 * std::numbers::pi);
    cairo_fill(cr);
  }
  set_color(cr, kInk);
  draw_text(cr, s.label, x + lp.sample + lp.gap, cy, 0, 0.5);
}

void draw_legend(cairo_t* cr, const Layout& L, const Chart& c) {
  if (!has_legend(c)) return;
  const Sizes& z = L.z;
  const LegendPlan lp = plan_legend(cr, c, z);
  set_font(cr, z.legend_font);
  if (L.legend_below) {  // a strip under the x axis label, centred, outside the data
    const auto rows = strip_rows(lp, L.panel.w - 2 * z.pad);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      double w = 0;
      for (std::size_t k : rows[r]) w += lp.widths[k];
      double x = L.panel.x + 0.5 * (L.panel.w - w) + lp.pad;
      const double cy = L.plot.bottom() + L.legend_strip_y + (r + 0.5) * lp.row_h;
      for (std::size_t k : rows[r]) {
        draw_legend_entry(cr, c, lp, k, x, cy);
        x += lp.widths[k];
      }
    }
    return;
  }
  const Corner at = best_corner(L, c, lp);
  rounded_rect(cr, at.x + 0.5, at.y + 0.5, lp.box_w(), lp.box_h(), 3);
  cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
  cairo_fill_preserve(cr);
  set_color(cr, rgb(0xc8c8c8));
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  for (std::size_t k = 0; k < lp.rows.size(); ++k)
    draw_legend_entry(cr, c, lp, k, at.x + lp.pad, at.y + 0.6 * lp.pad + (k + 0.5) * lp.row_h);
}

// The layout the chart is drawn with: the legend inside the plot area where some corner hides
// no data, else in a strip below it.
Layout chart_layout(cairo_t* cr, const Chart& c, const Rect& panel) {
  Layout L = make_layout(cr, c, panel);
  if (!has_legend(c)) return L;
  const LegendPlan lp = plan_legend(cr, c, L.z);
  if (best_corner(L, c, lp).hidden == 0) return L;
  return make_layout(cr, c, panel, true);
}

}  // namespace

void draw_chart(cairo_t* cr, const Chart& chart, const Rect& panel) {
  const Layout L = chart_layout(cr, chart, panel);
  cairo_save(cr);
  cairo_rectangle(cr, panel.x, panel.y, panel.w, panel.h);
  cairo_clip(cr);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  draw_grid(cr, L, chart);

  cairo_save(cr);
  cairo_rectangle(cr, L.plot.x, L.plot.y, L.plot.w, L.plot.h);
  cairo_clip(cr);
  for (std::size_t i = 0; i < chart.series.size(); ++i) draw_series(cr, L, chart.series[i], series_color(chart, i));
  cairo_restore(cr);

  draw_axes(cr, L, chart);
  draw_legend(cr, L, chart);
  cairo_restore(cr);
}

Rect chart_plot_area(const Chart& chart, int width, int height) {
  if (width <= 0 || height <= 0) throw std::runtime_error("plot: chart size must be positive");
  Canvas scratch(1, 1);  // only for measuring text
  return chart_layout(scratch.cr(), chart, Rect{0, 0, double(width), double(height)}).plot;
}

void write_chart(const Chart& chart, const std::string& path, ImageFormat format, int width, int height) {
  if (width <= 0 || height <= 0)
    throw std::runtime_error("plot: chart size must be positive, got " + std::to_string(width) + " x " +
                             std::to_string(height) + " for '" + path + "'");
  write_image(width, height, format, path,
              [&](cairo_t* cr) { draw_chart(cr, chart, Rect{0, 0, double(width), double(height)}); });
}

void write_chart_png(const Chart& chart, const std::string& path, int width, int height) {
  write_chart(chart, path, ImageFormat::png, width, height);
}

void write_chart_grid(const std::vector<Chart>& charts, int columns, const std::string& title, const std::string& path,
                      ImageFormat format, int panel_width, int panel_height) {
  if (columns < 1) throw std::runtime_error("plot: a chart grid needs at least one column ('" + path + "')");
  if (panel_width <= 0 || panel_height <= 0)
    throw std::runtime_error("plot: panel size must be positive ('" + path + "')");
  const int n = static_cast<int>(charts.size());
  const int cols = std::clamp(n, 1, columns);
  const int rows = std::max(1, (n + cols - 1) / cols);
  const double title_font = 20 * std::clamp(panel_width / 700.0, 0.9, 1.6);
  const int title_h = title.empty() ? 0 : static_cast<int>(std::ceil(2.4 * title_font));
  const int width = cols * panel_width;
  write_image(width, title_h + rows * panel_height, format, path, [&](cairo_t* cr) {
    for (int k = 0; k < n; ++k) {
      const Rect panel{double((k % cols) * panel_width), double(title_h + (k / cols) * panel_height),
                       double(panel_width), double(panel_height)};
      draw_chart(cr, charts[static_cast<std::size_t>(k)], panel);
    }
    if (!title.empty()) {
      set_font(cr, title_font, true);
      fit_font(cr, title, 0.96 * width, 0.6 * title_font);
      set_color(cr, kInk);
      draw_text(cr, title, 0.5 * width, 0.5 * title_h + 0.2 * title_font, 0.5, 0.5);
    }
  });
}

void write_chart_grid_png(const std::vector<Chart>& charts, int columns, const std::string& title,
                          const std::string& path, int panel_width, int panel_height) {
  write_chart_grid(charts, columns, title, path, ImageFormat::png, panel_width, panel_height);
}

}  // namespace dem::plot
