#include "plot/field_picture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "common/format.hpp"
#include "plot/axis.hpp"
#include "plot/clip.hpp"

namespace dem::plot {
namespace {

constexpr Color kInk = rgb(0x222222);
constexpr double kTwoPi = 2 * std::numbers::pi;
// Paths are flushed to Cairo in chunks: long enough to amortise the fill, short enough to keep
// the rasteriser's edge lists small.
constexpr std::size_t kBatch = 4096;

bool same(const Color& a, const Color& b) { return a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a; }
bool same(const std::optional<Color>& a, const std::optional<Color>& b) {
  return a.has_value() == b.has_value() && (!a || same(*a, *b));
}

std::string short_number(double v) { return format_number(v, 3); }

// Everything the picture needs to know about its own layout.
struct Geometry {
  FieldLayout L;
  double s = 1, title_font = 17, text_font = 13, pad = 14;
  bool side = false;
  double side_x = 0;
  double legend_w = 0, legend_h = 0, row_h = 0;
  double keys_y = 0, keys_h = 0, key_sample = 0;  // line keys: top (from the window's top), height, sample length
  std::vector<std::string> title_lines;  // the title, in one or two lines that fit the width
  double title_size = 17;
  Rect bar;  // colorbar gradient
  std::vector<std::pair<double, std::string>> bar_labels;  // value, text
};

void check(const FieldPicture& p, int width_px) {
  if (width_px <= 0) throw std::runtime_error("plot: picture width must be positive, got " + std::to_string(width_px));
  const bool finite = std::isfinite(p.xmin) && std::isfinite(p.xmax) && std::isfinite(p.ymin) && std::isfinite(p.ymax);
  if (!finite || !(p.xmax > p.xmin) || !(p.ymax > p.ymin))
    throw std::runtime_error("plot: invalid picture window x [" + std::to_string(p.xmin) + ", " +
                             std::to_string(p.xmax) + "], y [" + std::to_string(p.ymin) + ", " +
                             std::to_string(p.ymax) + "]");
}

// The title in one line, shrunk by at most a quarter, or else in two lines split at the ", " or
// " (" nearest its middle, each shrunk to fit (never below 60 %).
void fit_title(cairo_t* cr, const std::string& title, double room, double size, Geometry& g) {
  g.title_lines.clear();
  g.title_size = size;
  if (title.empty()) return;
  set_font(cr, size, true);
  if (0.75 * text_width(cr, title) <= room) {
    g.title_size = fit_font(cr, title, room, 0.75 * size);
    g.title_lines = {title};
    return;
  }
  std::size_t best = std::string::npos;
  for (const char* sep : {", ", " ("})
    for (std::size_t k = title.find(sep); k != std::string::npos; k = title.find(sep, k + 1)) {
      const auto dist = [&](std::size_t i) { return std::abs(static_cast<double>(i) - 0.5 * title.size()); };
      if (best == std::string::npos || dist(k) < dist(best)) best = k;
    }
  if (best == std::string::npos) {
    g.title_size = fit_font(cr, title, room, 0.6 * size);
    g.title_lines = {title};
    return;
  }
  const bool comma = title.compare(best, 2, ", ") == 0;
  g.title_lines = {title.substr(0, comma ? best + 1 : best), title.substr(best + 1)};
  double s = size;
  for (const auto& line : g.title_lines) {
    set_font(cr, size, true);
    s = std::min(s, fit_font(cr, line, room, 0.6 * size));
  }
  g.title_size = s;
}

Geometry make_geometry(cairo_t* cr, const FieldPicture& p, int width_px) {
  check(p, width_px);
  Geometry g;
  g.s = std::clamp(width_px / 1000.0, 0.85, 1.6);
  g.title_font = 17 * g.s;
  g.text_font = 13 * g.s;
  g.pad = 14 * g.s;
  const double s = g.s;

  fit_title(cr, p.title, width_px - 2 * g.pad, g.title_font, g);
  set_font(cr, g.title_size, true);
  const double title_cap = cap_height(cr);
  const double title_block =
      g.title_lines.empty() ? 0 : title_cap * (1 + 1.6 * static_cast<double>(g.title_lines.size() - 1));
  set_font(cr, g.text_font);
  const double cap = cap_height(cr);

  // Side column: legend on top, colorbar below.
  g.row_h = 1.9 * cap;
  if (!p.legend.empty()) {
    double lw = 0;
    for (const auto& e : p.legend) lw = std::max(lw, text_width(cr, e.label));
    g.legend_w = 2 * 8 * s + 11 * s + 7 * s + lw;
    g.legend_h = 2 * 6 * s + g.row_h * p.legend.size();
  }
  // Line keys below the legend: a sample line (at the picture's scale if it has a length) and
  // its label. The scale is not known yet: the longest sample is bounded by the side column.
  double keys_w = 0;
  if (!p.line_keys.empty()) {
    double lw = 0, widest = 0;
    for (const auto& k : p.line_keys) {
      lw = std::max(lw, text_width(cr, k.label));
      widest = std::max(widest, k.width_px);
    }
    // Long enough for the longest length key: the window is at most this wide, so its scale at
    // most this large.
    const double max_scale = (width_px - 2 * g.pad) / (p.xmax - p.xmin);
    double longest = 0;
    for (const auto& k : p.line_keys) longest = std::max(longest, k.length * max_scale);
    g.key_sample = std::clamp(longest, 28 * s, 160 * s);
    g.keys_y = g.legend_h + (p.legend.empty() ? 0 : 10 * s);
    g.keys_h = 2 * 6 * s + std::max(g.row_h, widest + 6 * s) * p.line_keys.size();
    keys_w = 2 * 8 * s + g.key_sample + 7 * s + lw;
  }
  double cb_w = 0, cb_label_h = 0;
  if (p.colorbar) {
    const ColorBar& cb = *p.colorbar;
    g.bar_labels = {{cb.min, short_number(cb.min)}, {cb.max, short_number(cb.max)}};
    if (cb.max > cb.min) {
      const double step = nice_step(cb.min, cb.max);
      for (double t : nice_ticks({cb.min, cb.max, false})) g.bar_labels.emplace_back(t, tick_label(t, step));
    }
    double tw = 0;
    for (const auto& bl : g.bar_labels) tw = std::max(tw, text_width(cr, bl.second));
    cb_w = std::max(16 * s + 8 * s + tw, text_width(cr, cb.label));
    cb_label_h = cb.label.empty() ? 0.5 * cap : cap + 10 * s;
  }
  g.side = !p.legend.empty() || p.colorbar || !p.line_keys.empty();
  const double side_w = std::max({g.legend_w, cb_w, keys_w});
  const double right = g.side ? 18 * s + side_w + g.pad : g.pad;

  const double top = g.pad + (p.title.empty() ? 0 : title_block + 12 * s);
  const double bottom = g.pad + 12 * s + cap;  // scale bar
  FieldLayout& L = g.L;
  L.width = width_px;
  L.xmin = p.xmin;
  L.ymin = p.ymin;
  L.window.x = std::round(g.pad);
  L.window.y = std::round(top);
  L.window.w = std::max(1.0, std::round(width_px - g.pad - right));
  L.scale = L.window.w / (p.xmax - p.xmin);
  L.window.h = std::max(1.0, (p.ymax - p.ymin) * L.scale);

  const double above_bar = g.keys_h > 0 ? g.keys_y + g.keys_h : g.legend_h;
  const double gap = (above_bar > 0 && p.colorbar) ? 20 * s : 0;
  const double min_bar = 120 * s;
  double body = L.window.h;
  if (p.colorbar) {
    const double bar_h = std::clamp(0.6 * L.window.h - above_bar - gap - cb_label_h, min_bar, 360 * s);
    body = std::max(body, above_bar + gap + cb_label_h + bar_h + 0.5 * cap);
    g.bar = Rect{0, L.window.y + above_bar + gap + cb_label_h, 16 * s, bar_h};
  } else {
    body = std::max(body, above_bar);
  }
  g.side_x = L.window.right() + 18 * s;
  g.bar.x = g.side_x;
  const double h = top + body + bottom;
  if (!(h < 1e6)) throw std::runtime_error("plot: picture window aspect ratio gives an image too tall to draw");
  L.height = static_cast<int>(std::ceil(h));
  return g;
}

void draw_disks(cairo_t* cr, const FieldPicture& p, const FieldLayout& L, const Rect& cull) {
  if (p.disks.empty()) return;
  // One rim width for the picture, from the typical disk size, so rims never swamp small disks.
  double sum = 0;
  const std::size_t sample = std::min<std::size_t>(p.disks.size(), 1000);
  for (std::size_t i = 0; i < sample; ++i) sum += std::abs(p.disks[i].r) * L.scale;
  const double rim = std::clamp(0.12 * sum / sample, 0.3, 1.0);

  // An opaque disk with a rim is drawn as the rim-coloured disk and the fill disk inset by the
  // rim width: two fills cost a third of a fill plus a stroke, which matters at 30000 disks.
  std::vector<double> batch;  // x, y, r in pixels
  const Disk* head = nullptr;  // style of the current batch
  auto path = [&](double inset) {
    for (std::size_t k = 0; k < batch.size(); k += 3) {
      const double r = batch[k + 2] - inset;
      if (r <= 0) continue;
      cairo_new_sub_path(cr);
      cairo_arc(cr, batch[k], batch[k + 1], r, 0, kTwoPi);
    }
  };
  auto flush = [&] {
    if (batch.empty()) return;
    if (!head->outline) {
      path(0);
      set_color(cr, head->fill);
      cairo_fill(cr);
    } else if (head->fill.a >= 1.0) {
      path(0);
      set_color(cr, *head->outline);
      cairo_fill(cr);
      path(rim);
      set_color(cr, head->fill);
      cairo_fill(cr);
    } else {  // translucent fill: the rim must not show through it
      path(0.5 * rim);
      set_color(cr, head->fill);
      cairo_fill_preserve(cr);
      set_color(cr, *head->outline);
      cairo_set_line_width(cr, rim);
      cairo_stroke(cr);
    }
    batch.clear();
  };
  for (const Disk& d : p.disks) {
    if (!std::isfinite(d.x) || !std::isfinite(d.y) || !(d.r > 0)) continue;
    const double x = L.px(d.x), y = L.py(d.y), r = d.r * L.scale;
    if (x + r < cull.x || x - r > cull.right() || y + r < cull.y || y - r > cull.bottom() || r > 1e6) continue;
    if (!batch.empty() && (batch.size() >= 3 * kBatch || !same(d.fill, head->fill) || !same(d.outline, head->outline)))
      flush();
    if (batch.empty()) head = &d;
    batch.insert(batch.end(), {x, y, r});
  }
  flush();
}

void draw_segments(cairo_t* cr, const FieldPicture& p, const FieldLayout& L, const Rect& cull) {
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  std::size_t batch = 0;
  const Segment* head = nullptr;
  auto flush = [&] {
    if (batch == 0) return;
    set_color(cr, head->color);
    cairo_set_line_width(cr, head->width_px);
    cairo_stroke(cr);
    batch = 0;
  };
  for (const Segment& sg : p.segments) {
    if (!(sg.width_px > 0)) continue;
    double x0 = L.px(sg.x0), y0 = L.py(sg.y0), x1 = L.px(sg.x1), y1 = L.py(sg.y1);
    if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) continue;
    const Rect grown{cull.x - sg.width_px, cull.y - sg.width_px, cull.w + 2 * sg.width_px, cull.h + 2 * sg.width_px};
    if (!clip_segment(x0, y0, x1, y1, grown)) continue;
    if (batch > 0 && (batch >= kBatch || !same(sg.color, head->color) || sg.width_px != head->width_px)) flush();
    if (batch == 0) head = &sg;
    cairo_move_to(cr, x0, y0);
    cairo_line_to(cr, x1, y1);
    ++batch;
  }
  flush();
}

void draw_markers(cairo_t* cr, const FieldPicture& p, const FieldLayout& L, const Rect& cull) {
  std::size_t batch = 0;
  const Marker* head = nullptr;
  auto flush = [&] {
    if (batch == 0) return;
    set_color(cr, head->color);
    cairo_fill(cr);
    batch = 0;
  };
  for (const Marker& m : p.markers) {
    if (!(m.size_px > 0)) continue;
    const double x = L.px(m.x), y = L.py(m.y), r = 0.5 * m.size_px;
    if (!std::isfinite(x) || !std::isfinite(y)) continue;
    if (x + r < cull.x || x - r > cull.right() || y + r < cull.y || y - r > cull.bottom()) continue;
    if (batch > 0 && (batch >= kBatch || !same(m.color, head->color) || m.size_px != head->size_px)) flush();
    if (batch == 0) head = &m;
    cairo_new_sub_path(cr);
    cairo_arc(cr, x, y, r, 0, kTwoPi);
    ++batch;
  }
  flush();
}

void draw_scale_bar(cairo_t* cr, const FieldPicture& p, const Geometry& g) {
  const FieldLayout& L = g.L;
  const ScaleBar sb = nice_scale_bar(0.2 * (p.xmax - p.xmin));
  const double len = sb.length * L.scale;
  if (!(len >= 4)) return;
  set_font(cr, g.text_font);
  const double cap = cap_height(cr);
  const double y = L.window.bottom() + 12 * g.s + 0.5 * cap;
  const double x0 = L.window.x, x1 = L.window.x + len;
  set_color(cr, kInk);
  cairo_rectangle(cr, x0, y - 1.5 * g.s, len, 3 * g.s);
  cairo_fill(cr);
  cairo_set_line_width(cr, 1.0);
  for (double x : {x0 + 0.5, x1 - 0.5}) {
    cairo_move_to(cr, x, y - 4 * g.s);
    cairo_line_to(cr, x, y + 4 * g.s);
  }
  cairo_stroke(cr);
  draw_text(cr, sb.label, x1 + 7 * g.s, y, 0, 0.5);
}

void draw_side(cairo_t* cr, const FieldPicture& p, const Geometry& g) {
  const double s = g.s;
  set_font(cr, g.text_font);
  const double cap = cap_height(cr);
  if (!p.legend.empty()) {
    const double x = g.side_x, y = g.L.window.y;
    cairo_rectangle(cr, x + 0.5, y + 0.5, g.legend_w, g.legend_h);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_fill_preserve(cr);
    set_color(cr, rgb(0xc8c8c8));
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    for (std::size_t k = 0; k < p.legend.size(); ++k) {
      const double cy = y + 6 * s + (k + 0.5) * g.row_h;
      const double sw = 11 * s;
      cairo_rectangle(cr, x + 8 * s, cy - 0.5 * sw, sw, sw);
      set_color(cr, p.legend[k].color);
      cairo_fill_preserve(cr);
      set_color(cr, rgb(0x555555));
      cairo_set_line_width(cr, 0.8);
      cairo_stroke(cr);
      set_color(cr, kInk);
      draw_text(cr, p.legend[k].label, x + 8 * s + sw + 7 * s, cy, 0, 0.5);
    }
  }
  if (!p.line_keys.empty()) {
    const double x = g.side_x, y = g.L.window.y + g.keys_y;
    double w = 0;
    for (const auto& k : p.line_keys) w = std::max(w, text_width(cr, k.label));
    w += 2 * 8 * s + g.key_sample + 7 * s;
    cairo_rectangle(cr, x + 0.5, y + 0.5, w, g.keys_h);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_fill_preserve(cr);
    set_color(cr, rgb(0xc8c8c8));
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    double widest = 0;
    for (const auto& k : p.line_keys) widest = std::max(widest, k.width_px);
    const double row = std::max(g.row_h, widest + 6 * s);
    for (std::size_t i = 0; i < p.line_keys.size(); ++i) {
      const LineKey& k = p.line_keys[i];
      const double cy = y + 6 * s + (i + 0.5) * row;
      // A length key is drawn at the picture's scale, centred in the sample box.
      const double len = k.length > 0 ? std::min(g.key_sample, k.length * g.L.scale) : g.key_sample;
      const double x0 = x + 8 * s + 0.5 * (g.key_sample - len);
      set_color(cr, k.color);
      cairo_set_line_width(cr, k.width_px);
      cairo_set_line_cap(cr, k.length > 0 ? CAIRO_LINE_CAP_BUTT : CAIRO_LINE_CAP_ROUND);
      cairo_move_to(cr, x0, cy);
      cairo_line_to(cr, x0 + len, cy);
      cairo_stroke(cr);
      set_color(cr, kInk);
      draw_text(cr, k.label, x + 8 * s + g.key_sample + 7 * s, cy, 0, 0.5);
    }
  }
  if (p.colorbar) {
    const ColorBar& cb = *p.colorbar;
    const Rect& b = g.bar;
    set_color(cr, kInk);
    draw_text(cr, cb.label, b.x, b.y - 10 * s, 0, 1);
    cairo_pattern_t* grad = cairo_pattern_create_linear(0, b.bottom(), 0, b.y);
    for (int k = 0; k <= 32; ++k) {
      const Color c = viridis(k / 32.0);
      cairo_pattern_add_color_stop_rgb(grad, k / 32.0, c.r, c.g, c.b);
    }
    cairo_rectangle(cr, b.x, b.y, b.w, b.h);
    cairo_set_source(cr, grad);
    cairo_fill(cr);
    cairo_pattern_destroy(grad);
    set_color(cr, rgb(0x555555));
    cairo_set_line_width(cr, 1.0);
    cairo_rectangle(cr, std::round(b.x) + 0.5, std::round(b.y) + 0.5, std::round(b.w) - 1, std::round(b.h) - 1);
    cairo_stroke(cr);

    // min and max always; interior nice ticks where they do not crowd the ends.
    const double span = cb.max - cb.min;
    auto pos = [&](double v) { return span != 0 ? b.bottom() - (v - cb.min) / span * b.h : b.y + 0.5 * b.h; };
    for (std::size_t k = 0; k < g.bar_labels.size(); ++k) {
      const auto& [v, text] = g.bar_labels[k];
      const double y = k == 0 ? b.bottom() : k == 1 ? b.y : pos(v);
      if (k >= 2 && (std::abs(y - b.bottom()) < 1.8 * cap || std::abs(y - b.y) < 1.8 * cap)) continue;
      set_color(cr, rgb(0x555555));
      cairo_move_to(cr, b.right(), std::round(y) + 0.5);
      cairo_line_to(cr, b.right() + 4 * s, std::round(y) + 0.5);
      cairo_stroke(cr);
      set_color(cr, kInk);
      draw_text(cr, text, b.right() + 7 * s, y, 0, 0.5);
    }
  }
}

void draw_geometry(cairo_t* cr, const FieldPicture& p, const Geometry& g, double ox, double oy) {
  const FieldLayout& L = g.L;
  cairo_save(cr);
  cairo_translate(cr, ox, oy);
  cairo_rectangle(cr, 0, 0, L.width, L.height);
  cairo_clip(cr);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);

  cairo_save(cr);
  cairo_rectangle(cr, L.window.x, L.window.y, L.window.w, L.window.h);
  cairo_clip(cr);
  const Rect cull{L.window.x - 2, L.window.y - 2, L.window.w + 4, L.window.h + 4};
  cairo_set_tolerance(cr, 0.25);  // a quarter pixel is invisible on small circles and halves the tessellation
  draw_disks(cr, p, L, cull);
  draw_segments(cr, p, L, cull);
  draw_markers(cr, p, L, cull);
  cairo_restore(cr);

  set_color(cr, rgb(0x8a8a8a));
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, L.window.x - 0.5, L.window.y - 0.5, L.window.w + 1, L.window.h + 1);
  cairo_stroke(cr);

  if (!g.title_lines.empty()) {
    set_font(cr, g.title_size, true);
    set_color(cr, kInk);
    const double cap = cap_height(cr);
    const std::size_t n = g.title_lines.size();
    for (std::size_t k = 0; k < n; ++k)
      draw_text(cr, g.title_lines[k], 0.5 * L.width, L.window.y - 12 * g.s - 1.6 * cap * static_cast<double>(n - 1 - k),
                0.5, 1);
  }
  draw_scale_bar(cr, p, g);
  draw_side(cr, p, g);
  cairo_restore(cr);
}

}  // namespace

FieldLayout field_layout(const FieldPicture& picture, int width_px) {
  check(picture, width_px);
  Canvas scratch(1, 1);  // only for measuring text
  return make_geometry(scratch.cr(), picture, width_px).L;
}

void draw_field(cairo_t* cr, const FieldPicture& picture, double x, double y, int width_px) {
  draw_geometry(cr, picture, make_geometry(cr, picture, width_px), x, y);
}

void write_field(const FieldPicture& picture, const std::string& path, ImageFormat format, int width_px) {
  const FieldLayout L = field_layout(picture, width_px);
  write_image(L.width, L.height, format, path, [&](cairo_t* cr) { draw_field(cr, picture, 0, 0, width_px); });
}

void write_field_png(const FieldPicture& picture, const std::string& path, int width_px) {
  write_field(picture, path, ImageFormat::png, width_px);
}

void write_field_grid(const std::vector<FieldPicture>& pictures, int columns, const std::string& title,
                      const std::string& path, ImageFormat format, int panel_width_px) {
  if (columns < 1) throw std::runtime_error("plot: a picture grid needs at least one column ('" + path + "')");
  if (panel_width_px <= 0) throw std::runtime_error("plot: panel width must be positive ('" + path + "')");
  const int n = static_cast<int>(pictures.size());
  const int cols = std::clamp(n, 1, columns);
  std::vector<FieldLayout> layouts;
  for (const auto& p : pictures) layouts.push_back(field_layout(p, panel_width_px));
  std::vector<int> row_h;
  for (int k = 0; k < n; ++k) {
    if (k % cols == 0) row_h.push_back(0);
    row_h.back() = std::max(row_h.back(), layouts[static_cast<std::size_t>(k)].height);
  }
  if (row_h.empty()) row_h.push_back(panel_width_px / 2);
  const double title_font = 20 * std::clamp(panel_width_px / 800.0, 0.9, 1.6);
  const int title_h = title.empty() ? 0 : static_cast<int>(std::ceil(2.4 * title_font));
  int height = title_h;
  for (int h : row_h) height += h;
  const int width = cols * panel_width_px;
  write_image(width, height, format, path, [&](cairo_t* cr) {
    int y = title_h;
    for (int k = 0; k < n; ++k) {
      if (k > 0 && k % cols == 0) y += row_h[static_cast<std::size_t>(k / cols - 1)];
      draw_field(cr, pictures[static_cast<std::size_t>(k)], (k % cols) * panel_width_px, y, panel_width_px);
    }
    if (!title.empty()) {
      set_font(cr, title_font, true);
      fit_font(cr, title, 0.96 * width, 0.6 * title_font);
      set_color(cr, kInk);
      draw_text(cr, title, 0.5 * width, 0.55 * title_h, 0.5, 0.5);
    }
  });
}

void write_field_grid_png(const std::vector<FieldPicture>& pictures, int columns, const std::string& title,
                          const std::string& path, int panel_width_px) {
  write_field_grid(pictures, columns, title, path, ImageFormat::png, panel_width_px);
}

ScaleBar nice_scale_bar(double max_length) {
  if (!(max_length > 0) || !std::isfinite(max_length)) return {};
  const double p = std::pow(10.0, std::floor(std::log10(max_length)));
  const double m = max_length / p * (1 + 1e-9);
  const double len = (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
  char buf[32];
  if (len >= 1 - 1e-12)
    std::snprintf(buf, sizeof buf, "%g m", len);
  else if (len >= 0.01 - 1e-15)
    std::snprintf(buf, sizeof buf, "%g cm", len * 100);
  else if (len >= 1e-3 - 1e-18)
    std::snprintf(buf, sizeof buf, "%g mm", len * 1e3);
  else if (len >= 1e-6 - 1e-21)
    std::snprintf(buf, sizeof buf, "%g \u00b5m", len * 1e6);
  else
    std::snprintf(buf, sizeof buf, "%g m", len);
  return {len, buf};
}

}  // namespace dem::plot
