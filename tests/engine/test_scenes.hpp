#pragma once
// Small scenes for the engine's verification tests.
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "engine/core/simulation.hpp"
#include "engine/io/particle_file.hpp"

namespace dem::testing {

// Particle contact law of Table 1 without bonds, with the given friction and rolling.
inline RockContactLaw particle_law(double mu = 1.0, double beta = 1.5, bool bonds = false) {
  RockContactParams p;
  p.particle = ParticleContactParams{3.0e8, 1.2e8, mu, beta};
  return RockContactLaw(p, bonds);
}

inline SimulationSettings settings(double dt, double damping = 0.0, double skin = 1e-4) {
  SimulationSettings s;
  s.dt = dt;
  s.local_damping = damping;
  s.skin = skin;
  return s;
}

// sqrt(m/k) of a disk of radius r, density 2700, L = 1 against stiffness k.
inline double disk_time(double r, double k) { return std::sqrt(2700.0 * std::numbers::pi * r * r / k); }

// Disks of radii in [r_lo, r_hi] on a jittered square lattice filling [0,w] x [0,h].
inline Particles lattice_disks(double w, double h, double r_lo, double r_hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> rad(r_lo, r_hi), jit(-0.1, 0.1);
  Particles p;
  const double pitch = 2.05 * r_hi;
  for (double y = r_hi; y < h - r_hi; y += pitch)
    for (double x = r_hi; x < w - r_hi; x += pitch)
      p.add(x + jit(rng) * (pitch - 2 * r_hi), y + jit(rng) * (pitch - 2 * r_hi), rad(rng), 2700, 1);
  return p;
}

// The shipped 3000-disk packing (over-compressed, out of equilibrium) with Table 1 bonds on
// 4 in 5 of its pairs, so that bonds break as it relaxes; particles reordered every 2 rebuilds,
// the time step 0.2 of the critical one. `box` is set to the packing's box length.
inline std::unique_ptr<Simulation> bonded_scene_3000(int threads, double* box = nullptr) {
  const ParticleFile f = read_particle_file(DEM_TEST_DATA "/scene_3000.txt");
  Particles p;
  for (std::size_t k = 0; k < f.x.size(); ++k) p.add(f.x[k], f.y[k], f.r[k], 2700, 1);
  SimulationSettings s = settings(1e-8, 0.3, 0.1e-3);
  s.resort_every = 2;
  s.threads = threads;
  auto sim = std::make_unique<Simulation>(p, Domain::open(), particle_law(1.0, 1.5, true), s);
  sim->install_bonds(0.0, [](std::int32_t a, std::int32_t b) { return (a + b) % 5 != 0; });
  sim->set_time_step(0.2 * sim->critical_time_step());
  if (box) *box = f.periodic_box->length_x();
  return sim;
}

}  // namespace dem::testing
