#include "neighbour_search.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <omp.h>

#include "errors.hpp"

namespace dem {

void wrap_positions(Particles& p, const Domain& d) {
  const std::size_t n = p.size();
  if (d.periodic_x) {
    const double lo = d.xlo, hi = d.xhi, len = d.length_x();
    for (std::size_t k = 0; k < n; ++k) {
      if (p.x[k] < lo) p.x[k] += len;
      if (p.x[k] >= hi) p.x[k] = std::max(p.x[k] - len, lo);
    }
  }
  if (d.periodic_y) {
    const double lo = d.ylo, hi = d.yhi, len = d.length_y();
    for (std::size_t k = 0; k < n; ++k) {
      if (p.y[k] < lo) p.y[k] += len;
      if (p.y[k] >= hi) p.y[k] = std::max(p.y[k] - len, lo);
    }
  }
}

void CellGrid::build(const Particles& p, const Domain& d, double min_cell) {
  const std::size_t n = p.size();
  double xmin = d.xlo, xmax = d.xhi, ymin = d.ylo, ymax = d.yhi;
  if (!d.periodic_x || !d.periodic_y) {
    double bx0 = 1e300, bx1 = -1e300, by0 = 1e300, by1 = -1e300;
    for (std::size_t k = 0; k < n; ++k) {
      bx0 = std::min(bx0, p.x[k]); bx1 = std::max(bx1, p.x[k]);
      by0 = std::min(by0, p.y[k]); by1 = std::max(by1, p.y[k]);
    }
    if (!d.periodic_x) { xmin = bx0; xmax = bx1 + 1e-12; }
    if (!d.periodic_y) { ymin = by0; ymax = by1 + 1e-12; }
  }
  auto cells_along = [min_cell](double len, bool periodic, const char* axis) {
    int c = std::max(1, static_cast<int>(std::floor(len / min_cell)));
    if (periodic && c < 3)
      throw InputError(std::string("periodic box too small in ") + axis +
                       ": it must be at least 3 neighbour cutoffs (2 r_max + skin) long");
    return c;
  };
  nx = cells_along(xmax - xmin, d.periodic_x, "x");
  ny = cells_along(ymax - ymin, d.periodic_y, "y");
  // Cap the grid for very sparse open scenes.
  while (static_cast<double>(nx) * ny > 4.0 * static_cast<double>(n) + 64 && !d.any_periodic()) {
    nx = std::max(1, nx / 2);
    ny = std::max(1, ny / 2);
  }
  x0 = xmin;
  y0 = ymin;
  const double cx = (xmax - xmin) / nx, cy = (ymax - ymin) / ny;
  cell = std::min(cx, cy);
  cell_of.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    int ix = std::clamp(static_cast<int>((p.x[k] - xmin) / cx), 0, nx - 1);
    int iy = std::clamp(static_cast<int>((p.y[k] - ymin) / cy), 0, ny - 1);
    cell_of[k] = iy * nx + ix;
  }
  const std::size_t n_cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  cell_begin.assign(n_cells + 1, 0);
  for (std::size_t k = 0; k < n; ++k) ++cell_begin[static_cast<std::size_t>(cell_of[k]) + 1];
  for (std::size_t c = 0; c < n_cells; ++c) cell_begin[c + 1] += cell_begin[c];
  members.resize(n);
  std::vector<std::int32_t> fill(cell_begin.begin(), cell_begin.end() - 1);
  for (std::size_t k = 0; k < n; ++k)
    members[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[k])]++)] = static_cast<std::int32_t>(k);
}

std::vector<std::int32_t> cell_order(const CellGrid& grid) { return grid.members; }

namespace {
struct Candidate {
  std::int32_t j;
  std::int8_t ix, iy;
};
}  // namespace

void find_pairs(const Particles& p, const Domain& d, const CellGrid& g, double skin, PairTopology& out) {
  const std::size_t n = p.size();
  const double lx = d.length_x(), ly = d.length_y();
  const int nthreads = omp_get_max_threads();
  std::vector<std::vector<std::int32_t>> bi(nthreads), bj(nthreads);
  std::vector<std::vector<std::int8_t>> bix(nthreads), biy(nthreads);

#pragma omp parallel if (n > 2048)
  {
    const int t = omp_get_thread_num();
    std::vector<Candidate> found;
    auto& oi = bi[t];
    auto& oj = bj[t];
    auto& oix = bix[t];
    auto& oiy = biy[t];
    // Static schedule: thread t owns the t-th contiguous block of particles, so the
    // concatenation of the blocks in thread order is sorted by i whatever the thread count.
#pragma omp for schedule(static)
    for (std::int64_t a = 0; a < static_cast<std::int64_t>(n); ++a) {
      found.clear();
      const int c = g.cell_of[a];
      const int cx = c % g.nx, cy = c / g.nx;
      const double xa = p.x[a], ya = p.y[a], ra = p.radius[a];
      for (int dy = -1; dy <= 1; ++dy) {
        int ny_ = cy + dy;
        std::int8_t imy = 0;
        if (ny_ < 0 || ny_ >= g.ny) {
          if (!d.periodic_y) continue;
          imy = ny_ < 0 ? -1 : 1;
          ny_ = (ny_ + g.ny) % g.ny;
        }
        for (int dx = -1; dx <= 1; ++dx) {
          int nx_ = cx + dx;
          std::int8_t imx = 0;
          if (nx_ < 0 || nx_ >= g.nx) {
            if (!d.periodic_x) continue;
            imx = nx_ < 0 ? -1 : 1;
            nx_ = (nx_ + g.nx) % g.nx;
          }
          const std::size_t cell = static_cast<std::size_t>(ny_) * g.nx + nx_;
          for (std::int32_t m = g.cell_begin[cell]; m < g.cell_begin[cell + 1]; ++m) {
            const std::int32_t b = g.members[m];
            if (b <= a) continue;
            const double ddx = xa - (p.x[b] + imx * lx);
            const double ddy = ya - (p.y[b] + imy * ly);
            const double cut = ra + p.radius[b] + skin;
            if (ddx * ddx + ddy * ddy < cut * cut) found.push_back({b, imx, imy});
          }
        }
      }
      std::sort(found.begin(), found.end(), [](const Candidate& u, const Candidate& v) { return u.j < v.j; });
      for (const auto& f : found) {
        oi.push_back(static_cast<std::int32_t>(a));
        oj.push_back(f.j);
        oix.push_back(f.ix);
        oiy.push_back(f.iy);
      }
    }
  }
  out.clear();
  for (int t = 0; t < nthreads; ++t) {
    out.i.insert(out.i.end(), bi[t].begin(), bi[t].end());
    out.j.insert(out.j.end(), bj[t].begin(), bj[t].end());
    out.image_x.insert(out.image_x.end(), bix[t].begin(), bix[t].end());
    out.image_y.insert(out.image_y.end(), biy[t].begin(), biy[t].end());
  }
  out.build_index(n, lx, ly);
}

}  // namespace dem
