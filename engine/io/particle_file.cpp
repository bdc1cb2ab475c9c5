#include "particle_file.hpp"

#include <fstream>
#include <sstream>

#include "core/errors.hpp"

namespace dem {

ParticleFile read_particle_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open particle file '" + path + "'");
  ParticleFile out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::istringstream ss(line);
    if (line[0] == '#') {
      std::string hash, key;
      ss >> hash >> key;
      if (key == "box_periodic_xy") {
        double xlo, xhi, ylo, yhi;
        if (!(ss >> xlo >> xhi >> ylo >> yhi) || !(xhi > xlo) || !(yhi > ylo))
          throw InputError(path + ":" + std::to_string(number) + ": box_periodic_xy needs xlo < xhi, ylo < yhi");
        out.periodic_box = Domain::periodic_box(xlo, xhi, ylo, yhi);
      }
      continue;
    }
    double x, y, r;
    if (!(ss >> x >> y >> r)) throw InputError(path + ":" + std::to_string(number) + ": expected 'x y r'");
    if (!(r > 0)) throw InputError(path + ":" + std::to_string(number) + ": radius must be > 0");
    out.x.push_back(x);
    out.y.push_back(y);
    out.r.push_back(r);
  }
  if (out.x.empty()) throw InputError("particle file '" + path + "' has no particles");
  return out;
}

}  // namespace dem
