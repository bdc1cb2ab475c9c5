#include "wall_contacts.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace dem {

Vec2 closest_point_on_segment(const Vec2& a, const Vec2& b, const Vec2& q) {
  const Vec2 ab = b - a;
  const double t = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return a + t * ab;
}

void rebuild_wall_contacts(const Particles& p, const std::vector<Wall>& walls, const std::vector<bool>& active,
                           double skin, WallContacts& c, const std::vector<std::int32_t>* remap) {
  std::map<std::pair<std::int32_t, std::int32_t>, double> kept;  // (particle, wall) -> shear
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.shear[k] == 0.0) continue;
    const std::int32_t q = remap ? (*remap)[static_cast<std::size_t>(c.particle[k])] : c.particle[k];
    kept[{q, c.wall[k]}] = c.shear[k];
  }
  c.clear();
  for (std::size_t q = 0; q < p.size(); ++q) {
    const Vec2 pos(p.x[q], p.y[q]);
    for (std::size_t w = 0; w < walls.size(); ++w) {
      if (!active[w]) continue;
      const Vec2 cp = closest_point_on_segment(walls[w].a, walls[w].b, pos);
      if ((pos - cp).norm() < p.radius[q] + skin) {
        c.particle.push_back(static_cast<std::int32_t>(q));
        c.wall.push_back(static_cast<std::int32_t>(w));
        auto it = kept.find({static_cast<std::int32_t>(q), static_cast<std::int32_t>(w)});
        c.shear.push_back(it == kept.end() ? 0.0 : it->second);
      }
    }
  }
}

double compute_wall_forces(const Particles& p, std::vector<Wall>& walls, WallContacts& c, double dt,
                           bool update_history, std::vector<double>& ext_fx, std::vector<double>& ext_fy,
                           std::vector<double>& ext_torque) {
  for (auto& w : walls) {
    w.force = Vec2::Zero();
    w.torque = 0.0;
    w.contacts = 0;
  }
  const double step = update_history ? dt : 0.0;
  double dissipated = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::int32_t q = c.particle[k];
    Wall& w = walls[static_cast<std::size_t>(c.wall[k])];
    const Vec2 pos(p.x[q], p.y[q]);
    const Vec2 cp = closest_point_on_segment(w.a, w.b, pos);
    const Vec2 d = pos - cp;
    const double dist = d.norm();
    const double r = p.radius[q];
    const double overlap = r - dist;
    if (overlap <= 0.0 || dist == 0.0) {
      dissipated += 0.5 * c.shear[k] * c.shear[k] / w.contact.ks;  // contact opened
      c.shear[k] = 0.0;
      continue;
    }
    const Vec2 n = d / dist;  // from the wall to the particle
    const Vec2 t(-n.y(), n.x());
    const Vec2 dv = Vec2(p.vx[q], p.vy[q]) - w.velocity;
    const double dus = step * (dv.dot(t) - r * p.omega[q]);
    const double fn = w.contact.kn * overlap;
    const SlipSpring s = slip_spring(c.shear[k], w.contact.ks, 1.0 / w.contact.ks, dus, w.contact.mu * fn);
    c.shear[k] = s.force;
    dissipated += s.dissipated;
    const Vec2 f = fn * n + s.force * t;  // on the particle
    ext_fx[q] += f.x();
    ext_fy[q] += f.y();
    ext_torque[q] += -r * s.force;
    w.force -= f;
    const Vec2 arm = cp - w.midpoint();
    w.torque -= arm.x() * f.y() - arm.y() * f.x();
    ++w.contacts;
  }
  return dissipated;
}

double wall_stored_energy(const Particles& p, const std::vector<Wall>& walls, const WallContacts& c) {
  double e = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::int32_t q = c.particle[k];
    const Wall& w = walls[static_cast<std::size_t>(c.wall[k])];
    const Vec2 pos(p.x[q], p.y[q]);
    const double overlap = p.radius[q] - (pos - closest_point_on_segment(w.a, w.b, pos)).norm();
    if (overlap > 0) e += 0.5 * w.contact.kn * overlap * overlap + spring_energy(c.shear[k], 1.0 / w.contact.ks);
  }
  return e;
}

}  // namespace dem
