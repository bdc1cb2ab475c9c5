#pragma once
// PNG pictures of a simulation state in the manner of the paper's Figs 6 to 9 (section 4):
//   (a) force chains: a line between the centres of each contact, width proportional to
//       |F_n|, compression dark, tension (bonds only) red; a key of three widths and their forces;
//   (b) principal stress vectors: per particle, a cross of two segments along the principal
//       axes of its average stress (particle_stress.hpp), lengths proportional to the principal
//       values, compression blue, tension red; a key of two lengths and their stresses;
//   (c) bonds: intact bonds grey, broken bonds (every failure event's pair, between the
//       particles' current centres) red on top;
//   (d) breakages: a dot at every bond failure, coloured by type (TST red and CST blue as in the
//       paper's Fig 9, tensile pink, compressive green: plot::failure_colors), with a legend of counts;
// all over the particles drawn faintly, joint particles (ParticleGroup::joint) in a second
// colour. A combined 2x2 grid shows the four side by side.
//
// Cheap at ~30000 particles: weak contacts and weakly stressed particles below a percentile are
// left out, line widths are quantised so that Cairo strokes them in few batches, and disks
// are drawn without rims.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/simulation.hpp"
#include "engine/fields/particle_stress.hpp"
#include "plot/field_picture.hpp"

namespace dem::fields {

// The colours of the pictures.
namespace picture_colors {
inline constexpr plot::Color rock = plot::rgb(0xdcdcdc);          // particles, faint
inline constexpr plot::Color joint = plot::rgb(0xf3c58e);         // joint particles
inline constexpr plot::Color compression = plot::rgb(0x1a1a1a);   // force chains
inline constexpr plot::Color tension = plot::rgb(0xd62728);       // force chains, tensile bonds
inline constexpr plot::Color stress_compression = plot::rgb(0x1f4e9c);
inline constexpr plot::Color stress_tension = plot::rgb(0xd62728);
inline constexpr plot::Color intact_bond = plot::rgb(0x6e6e6e);
inline constexpr plot::Color broken_bond = plot::rgb(0xd62728);
// Breakages, indexed by BondFailureType (none, tensile, compressive, tst, cst): the charts' colours.
inline constexpr plot::Color failure[5] = {plot::rgb(0x000000), plot::failure_colors::tensile,
                                           plot::failure_colors::compressive, plot::failure_colors::tst,
                                           plot::failure_colors::cst};
}  // namespace picture_colors

struct PictureOptions {
  int width_px = 1200;            // each single picture
  int grid_panel_width_px = 800;  // each panel of the 2x2 grid; line widths scale with it
  bool single_pictures = true;    // write the four pictures
  bool grid = true;               // write the 2x2 grid
  std::string title;              // put in front of every title (e.g. "alpha = 10%")
  std::optional<Window> window;   // world window (m); unset: the particles' extent (periodic
                                  // axes: the cell), with a 2% margin; from 500 particles on
                                  // without the 0.2 % most outlying on each side (disks flung out)
  bool draw_particles = true;

  // (a) Contacts with |F_n| below this quantile of the non-zero |F_n| are left out (0 draws
  // all); the widest line, at the largest |F_n|, is max_force_width_px.
  double force_percentile = 0.5;
  double max_force_width_px = 4.0;
  double min_force_width_px = 0.35;

  // (b) Particles whose largest |principal stress| is below this quantile are left out. A
  // principal value equal to the reference stress (the 99th percentile of the largest
  // |principal stress|) gives a segment stress_length mean particle diameters long; longer
  // ones are capped at twice that.
  double stress_percentile = 0.25;
  double stress_length = 1.6;
  double stress_width_px = 0.9;
  std::optional<double> porosity;  // for the particle stress (unset: the sample's)

  // (c), (d)
  double intact_bond_width_px = 0.7;
  double broken_bond_width_px = 1.6;
  double marker_px = 4.0;  // breakage dots: at least this, and at least half a mean particle
                           // diameter (at most 4 marker_px)
};

struct SnapshotPictures {
  plot::FieldPicture force_chains, principal_stress, bonds, breakages;
  std::vector<plot::FieldPicture> all() const { return {force_chains, principal_stress, bonds, breakages}; }
};

// The four pictures of the current state (no I/O). Pixel sizes are for options.width_px.
// Throws std::invalid_argument for percentiles outside [0, 1] or non-positive sizes.
SnapshotPictures snapshot_pictures(const Simulation& sim, const PictureOptions& options = {});

// Multiplies the pixel sizes of a picture (line widths, marker sizes) by `factor`.
void scale_pixel_sizes(plot::FieldPicture& picture, double factor);

// Writes stem + "_force_chains.png", "_principal_stress.png", "_bonds.png", "_breakages.png"
// (if options.single_pictures) and "_grid.png" (if options.grid), each atomically, and returns
// the paths written in that order. Throws std::runtime_error naming a file that could not be
// written.
std::vector<std::string> write_snapshot_pictures(const Simulation& sim, const std::string& path_stem,
                                                 const PictureOptions& options = {});

}  // namespace dem::fields
