#include "engine/fields/snapshot_pictures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <tuple>

#include "engine/fields/vtk_writer.hpp"

namespace dem::fields {
namespace {

namespace pc = picture_colors;
using plot::FieldPicture;
using plot::Segment;

// Line widths are quantised to this many levels, so that Cairo strokes them in few batches.
constexpr int kWidthLevels = 16;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// The q-quantile (0..1) of `v` (by value; v is reordered). Empty: 0.
double quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

void check(const PictureOptions& o) {
  auto fraction = [](double q, const char* name) {
    if (!(q >= 0 && q <= 1)) throw std::invalid_argument(std::string("fields: ") + name + " must be in [0, 1]");
  };
  auto positive = [](double v, const char* name) {
    if (!(v > 0)) throw std::invalid_argument(std::string("fields: ") + name + " must be > 0");
  };
  fraction(o.force_percentile, "force_percentile");
  fraction(o.stress_percentile, "stress_percentile");
  positive(o.width_px, "width_px");
  positive(o.grid_panel_width_px, "grid_panel_width_px");
  positive(o.max_force_width_px, "max_force_width_px");
  positive(o.min_force_width_px, "min_force_width_px");
  positive(o.stress_length, "stress_length");
  positive(o.stress_width_px, "stress_width_px");
  positive(o.intact_bond_width_px, "intact_bond_width_px");
  positive(o.broken_bond_width_px, "broken_bond_width_px");
  positive(o.marker_px, "marker_px");
}

// The particles' extent; with many particles the 0.2 % most outlying ones on each side are left
// out, so that a few disks flung out of a broken sample do not shrink the sample to a corner.
Window default_window(const Simulation& sim) {
  const Particles& p = sim.particles();
  const Domain& d = sim.domain();
  Window w{INFINITY, -INFINITY, INFINITY, -INFINITY};
  if (p.size() >= 500) {
    std::vector<double> lo_x, hi_x, lo_y, hi_y;
    for (std::size_t k = 0; k < p.size(); ++k) {
      lo_x.push_back(p.x[k] - p.radius[k]);
      hi_x.push_back(p.x[k] + p.radius[k]);
      lo_y.push_back(p.y[k] - p.radius[k]);
      hi_y.push_back(p.y[k] + p.radius[k]);
    }
    w = {quantile(lo_x, 0.002), quantile(hi_x, 0.998), quantile(lo_y, 0.002), quantile(hi_y, 0.998)};
  } else {
    for (std::size_t k = 0; k < p.size(); ++k) {
      w.xmin = std::min(w.xmin, p.x[k] - p.radius[k]);
      w.xmax = std::max(w.xmax, p.x[k] + p.radius[k]);
      w.ymin = std::min(w.ymin, p.y[k] - p.radius[k]);
      w.ymax = std::max(w.ymax, p.y[k] + p.radius[k]);
    }
  }
  if (d.periodic_x) w.xmin = d.xlo, w.xmax = d.xhi;
  if (d.periodic_y) w.ymin = d.ylo, w.ymax = d.yhi;
  const double margin = 0.02 * std::max(w.xmax - w.xmin, w.ymax - w.ymin);
  return {w.xmin - margin, w.xmax + margin, w.ymin - margin, w.ymax + margin};
}

// A picture with the window and the faint particles.
FieldPicture base_picture(const Simulation& sim, const PictureOptions& o, const Window& w, const std::string& what,
                          bool& has_joint) {
  FieldPicture pic;
  pic.title = o.title.empty() ? what : o.title + ": " + what;
  pic.xmin = w.xmin, pic.xmax = w.xmax, pic.ymin = w.ymin, pic.ymax = w.ymax;
  const Particles& p = sim.particles();
  has_joint = std::find(p.group.begin(), p.group.end(), ParticleGroup::joint) != p.group.end();
  if (o.draw_particles) {
    pic.disks.reserve(p.size());
    // Rock first, then joint, so that each colour is one batch.
    for (ParticleGroup g : {ParticleGroup::rock, ParticleGroup::joint})
      for (std::size_t k = 0; k < p.size(); ++k)
        if (p.group[k] == g)
          pic.disks.push_back({p.x[k], p.y[k], p.radius[k], g == ParticleGroup::joint ? pc::joint : pc::rock, {}});
  }
  return pic;
}

void particle_legend(FieldPicture& pic, const PictureOptions& o, bool has_joint) {
  if (!o.draw_particles) return;
  pic.legend.push_back({"rock particles", pc::rock});
  if (has_joint) pic.legend.push_back({"joint particles", pc::joint});
}

// Orders segments by width (thin under thick), then colour, so that equal styles are adjacent.
void sort_segments(std::vector<Segment>& s) {
  std::stable_sort(s.begin(), s.end(), [](const Segment& a, const Segment& b) {
    if (a.width_px != b.width_px) return a.width_px < b.width_px;
    return std::tie(a.color.r, a.color.g, a.color.b) < std::tie(b.color.r, b.color.g, b.color.b);
  });
}

void force_chains(const Simulation& sim, const std::vector<ContactSnapshot>& contacts, const PictureOptions& o,
                  FieldPicture& pic) {
  const Particles& p = sim.particles();
  std::vector<double> mags;
  mags.reserve(contacts.size());
  for (const ContactSnapshot& c : contacts)
    if (c.fn != 0 && std::isfinite(c.fn)) mags.push_back(std::abs(c.fn));
  const std::size_t loaded = mags.size();
  const double fmax = mags.empty() ? 0.0 : *std::max_element(mags.begin(), mags.end());
  const double threshold = o.force_percentile > 0 ? quantile(mags, o.force_percentile) : 0.0;
  std::size_t tensile = 0;
  if (fmax > 0) {
    for (const ContactSnapshot& c : contacts) {
      const double f = std::abs(c.fn);
      if (!(f > 0) || !std::isfinite(f) || f < threshold) continue;
      const int level = std::clamp(static_cast<int>(std::ceil(kWidthLevels * f / fmax)), 1, kWidthLevels);
      const double width = std::max(o.min_force_width_px, o.max_force_width_px * level / kWidthLevels);
      const double xi = p.x[c.i], yi = p.y[c.i];
      const bool tension = c.fn < 0;
      tensile += tension;
      pic.segments.push_back({xi, yi, xi - c.branch_x, yi - c.branch_y, width, tension ? pc::tension : pc::compression});
    }
  }
  sort_segments(pic.segments);
  pic.title += " (" + std::to_string(pic.segments.size()) + " of " + std::to_string(loaded) +
               " contacts, max |Fn| " + fmt(fmax) + " N)";
  pic.legend.push_back({"compression", pc::compression});
  if (tensile > 0) pic.legend.push_back({"tension", pc::tension});
  // What the widths mean: the widest line, and lines at a half and a quarter of its force.
  if (fmax > 0)
    for (double share : {1.0, 0.5, 0.25}) {
      const int level = std::clamp(static_cast<int>(std::ceil(kWidthLevels * share)), 1, kWidthLevels);
      pic.line_keys.push_back({"|Fn| = " + fmt(share * fmax) + " N",  pc::compression,
                               std::max(o.min_force_width_px, o.max_force_width_px * level / kWidthLevels), 0.0});
    }
}

void principal_stresses(const Simulation& sim, const std::vector<ContactSnapshot>& contacts, const PictureOptions& o,
                        FieldPicture& pic) {
  const Particles& p = sim.particles();
  StressOptions so;
  so.thickness = sim.settings().thickness;
  so.porosity = o.porosity;
  so.domain = &sim.domain();
  const std::vector<Tensor2> s = particle_stresses(p, contacts, so, wall_normal_contacts(p, sim.walls()));
  std::vector<PrincipalStress> pr(p.size());
  std::vector<double> mags;
  mags.reserve(p.size());
  double diameter = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    pr[k] = principal(s[k]);
    const double m = std::max(std::abs(pr[k].major), std::abs(pr[k].minor));
    if (m > 0 && std::isfinite(m)) mags.push_back(m);
    diameter += 2 * p.radius[k];
  }
  diameter /= static_cast<double>(std::max<std::size_t>(p.size(), 1));
  std::vector<double> copy = mags;
  const double reference = quantile(copy, 0.99);
  const double threshold = o.stress_percentile > 0 ? quantile(mags, o.stress_percentile) : 0.0;
  const double unit = reference > 0 ? o.stress_length * diameter / reference : 0.0;  // m per Pa, full length
  const double cap = 2 * o.stress_length * diameter;
  std::size_t drawn = 0;
  bool any_tension = false;
  for (std::size_t k = 0; k < p.size() && reference > 0; ++k) {
    const double m = std::max(std::abs(pr[k].major), std::abs(pr[k].minor));
    if (!(m > 0) || !std::isfinite(m) || m < threshold) continue;
    ++drawn;
    for (int axis = 0; axis < 2; ++axis) {
      const double v = axis == 0 ? pr[k].major : pr[k].minor;
      const double half = 0.5 * std::min(std::abs(v) * unit, cap);
      if (!(half > 0)) continue;
      const Vec2 dir = axis == 0 ? pr[k].major_direction() : pr[k].minor_direction();
      const bool tension = v < 0;
      any_tension |= tension;
      pic.segments.push_back({p.x[k] - half * dir.x(), p.y[k] - half * dir.y(), p.x[k] + half * dir.x(),
                              p.y[k] + half * dir.y(), o.stress_width_px,
                              tension ? pc::stress_tension : pc::stress_compression});
    }
  }
  sort_segments(pic.segments);
  pic.title += " (" + std::to_string(drawn) + " particles, reference " + fmt(reference) + " Pa)";
  pic.legend.push_back({"compression", pc::stress_compression});
  if (any_tension) pic.legend.push_back({"tension", pc::stress_tension});
  // The magnitude scale: a segment's length for the reference stress and half of it.
  if (reference > 0)
    for (double share : {1.0, 0.5})
      pic.line_keys.push_back({"|σ| = " + fmt(share * reference * 1e-6) + " MPa", pc::stress_compression,
                               o.stress_width_px * 1.5, share * reference * unit});
}

// Intact bonds from the contacts; broken bonds from the failure events, since a bond that
// opened at failure leaves the contact list (only bonds broken in compression keep the
// `broken` state). A broken bond is drawn between the current centres of its two particles
// (minimum image across periodic boundaries).
void bonds(const Simulation& sim, const std::vector<ContactSnapshot>& contacts, const PictureOptions& o,
           FieldPicture& pic) {
  const Particles& p = sim.particles();
  const Domain& d = sim.domain();
  std::size_t intact = 0;
  for (const ContactSnapshot& c : contacts) {
    if (c.bond != BondState::intact) continue;
    ++intact;
    const double xi = p.x[c.i], yi = p.y[c.i];
    pic.segments.push_back({xi, yi, xi - c.branch_x, yi - c.branch_y, o.intact_bond_width_px, pc::intact_bond});
  }
  const std::vector<std::int32_t> index = p.index_of_id();
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
  pairs.reserve(sim.failures().size());
  for (const BondFailure& f : sim.failures()) pairs.emplace_back(std::min(f.id_i, f.id_j), std::max(f.id_i, f.id_j));
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  auto image = [](double dx, bool periodic, double length) {
    return periodic && length > 0 ? dx - length * std::round(dx / length) : dx;
  };
  std::size_t broken = 0;
  for (const auto& [a, b] : pairs) {
    if (a < 0 || b < 0 || static_cast<std::size_t>(std::max(a, b)) >= index.size()) continue;
    const std::size_t i = static_cast<std::size_t>(index[a]), j = static_cast<std::size_t>(index[b]);
    const double dx = image(p.x[j] - p.x[i], d.periodic_x, d.length_x());
    const double dy = image(p.y[j] - p.y[i], d.periodic_y, d.length_y());
    pic.segments.push_back({p.x[i], p.y[i], p.x[i] + dx, p.y[i] + dy, o.broken_bond_width_px, pc::broken_bond});
    ++broken;
  }
  pic.title += " (" + std::to_string(intact) + " intact, " + std::to_string(broken) + " broken)";
  pic.legend.push_back({"intact bonds (" + std::to_string(intact) + ")", pc::intact_bond});
  pic.legend.push_back({"broken bonds (" + std::to_string(broken) + ")", pc::broken_bond});
}

void breakages(const Simulation& sim, const PictureOptions& o, FieldPicture& pic) {
  std::array<std::size_t, 5> count{};
  const auto& failures = sim.failures();
  for (const BondFailure& f : failures) ++count[static_cast<std::size_t>(f.type) % 5];
  for (std::size_t t = 1; t < 5; ++t)  // one batch per type
    for (const BondFailure& f : failures)
      if (static_cast<std::size_t>(f.type) == t) pic.markers.push_back({f.x, f.y, o.marker_px, pc::failure[t]});
  static constexpr const char* names[5] = {"none", "tensile", "compressive", "TST", "CST"};
  for (std::size_t t = 1; t < 5; ++t)
    pic.legend.push_back({std::string(names[t]) + " (" + std::to_string(count[t]) + ")", pc::failure[t]});
  pic.title += " (" + std::to_string(failures.size()) + " failures)";
}

}  // namespace

void scale_pixel_sizes(FieldPicture& picture, double factor) {
  for (Segment& s : picture.segments) s.width_px *= factor;
  for (plot::Marker& m : picture.markers) m.size_px *= factor;
  for (plot::LineKey& k : picture.line_keys) k.width_px *= factor;
}

SnapshotPictures snapshot_pictures(const Simulation& sim, const PictureOptions& o) {
  check(o);
  const Window w = o.window ? *o.window : default_window(sim);
  const std::vector<ContactSnapshot> contacts = sim.contacts();
  SnapshotPictures out;
  bool has_joint = false;
  out.force_chains = base_picture(sim, o, w, "force chains", has_joint);
  force_chains(sim, contacts, o, out.force_chains);
  out.principal_stress = base_picture(sim, o, w, "principal stresses", has_joint);
  principal_stresses(sim, contacts, o, out.principal_stress);
  out.bonds = base_picture(sim, o, w, "bonds", has_joint);
  bonds(sim, contacts, o, out.bonds);
  out.breakages = base_picture(sim, o, w, "bond breakages", has_joint);
  breakages(sim, o, out.breakages);
  for (FieldPicture* pic : {&out.force_chains, &out.principal_stress, &out.bonds, &out.breakages})
    particle_legend(*pic, o, has_joint);
  // Breakage dots at least half a particle across, so that they read at any particle size.
  const Particles& p = sim.particles();
  double diameter = 0;
  for (double r : p.radius) diameter += 2 * r;
  diameter /= static_cast<double>(std::max<std::size_t>(p.size(), 1));
  const double dot = std::clamp(0.5 * diameter * plot::field_layout(out.breakages, o.width_px).scale, o.marker_px,
                                4 * o.marker_px);
  for (plot::Marker& m : out.breakages.markers) m.size_px = dot;
  return out;
}

std::vector<std::string> write_snapshot_pictures(const Simulation& sim, const std::string& stem,
                                                 const PictureOptions& o) {
  SnapshotPictures pics = snapshot_pictures(sim, o);
  std::vector<std::string> written;
  if (o.single_pictures) {
    const std::pair<const FieldPicture*, const char*> items[] = {{&pics.force_chains, "_force_chains.png"},
                                                                 {&pics.principal_stress, "_principal_stress.png"},
                                                                 {&pics.bonds, "_bonds.png"},
                                                                 {&pics.breakages, "_breakages.png"}};
    for (const auto& item : items) {
      const std::string path = stem + item.second;
      write_atomically(path, [&](const std::string& tmp) { plot::write_field_png(*item.first, tmp, o.width_px); });
      written.push_back(path);
    }
  }
  if (o.grid) {
    const double factor = static_cast<double>(o.grid_panel_width_px) / o.width_px;
    std::vector<FieldPicture> panels;
    panels.reserve(4);
    for (FieldPicture* pic : {&pics.force_chains, &pics.principal_stress, &pics.bonds, &pics.breakages}) {
      scale_pixel_sizes(*pic, factor);
      panels.push_back(std::move(*pic));
    }
    std::string title = o.title.empty() ? std::string("snapshot") : o.title;
    title += ": t = " + fmt(sim.time()) + " s, step " + std::to_string(sim.step()) + ", " +
             std::to_string(sim.particles().size()) + " particles";
    const std::string path = stem + "_grid.png";
    write_atomically(path, [&](const std::string& tmp) {
      plot::write_field_grid_png(panels, 2, title, tmp, o.grid_panel_width_px);
    });
    written.push_back(path);
  }
  return written;
}

}  // namespace dem::fields
