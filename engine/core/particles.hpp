#pragma once
// Disks stored as structure of arrays, so the contact and integration loops vectorise.
#include <cstdint>
#include <vector>

namespace dem {

// Groups a particle can belong to; joint particles never receive bonds (paper section 3.2).
enum class ParticleGroup : std::uint8_t { rock = 0, joint = 1 };

struct Particles {
  // Kinematics. Between steps velocities are full-step values v_n; inside a step the
  // integrator holds half-step values v_{n+1/2} (velocity Verlet).
  std::vector<double> x, y;
  std::vector<double> vx, vy;
  std::vector<double> theta, omega;  // rotation about z (rad) and its rate
  // Total force and torque of the last evaluation (contacts + walls + damping).
  std::vector<double> fx, fy, torque;
  // Properties.
  std::vector<double> radius, mass, inertia;
  std::vector<std::int32_t> id;  // persistent identity: input order, survives reordering
  std::vector<ParticleGroup> group;

  std::size_t size() const { return x.size(); }

  // A disk of radius r, density rho and out-of-plane thickness L:
  // m = rho*pi*r^2*L, I = m*r^2/2 (MODEL-NOTES, units and geometry).
  void add(double px, double py, double r, double rho, double thickness,
           ParticleGroup g = ParticleGroup::rock);

  // Reorders every array so that new index k holds old particle order[k].
  void permute(const std::vector<std::int32_t>& order);

  // Index of each persistent id (inverse of `id`).
  std::vector<std::int32_t> index_of_id() const;
};

}  // namespace dem
