#pragma once
// Settings shared by the virtual lab tests (uniaxial compression, Brazilian, direct shear):
// how fine, how fast and how long. docs/speed-accuracy.md measures what each costs and how far
// it is from converged: at these defaults the UCS peak is ~4% and the direct shear peak ~9%
// above the slowest-rate value; `dem converge choose` gives the cheapest settings inside a tolerance.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace dem {
class Simulation;
}

namespace dem::lab {

struct LabSettings {
  double dt_factor = 0.2;      // time step as a fraction of the critical step
  double local_damping = 0.7;  // PFC local damping
  double loading_speed = 0.05; // platen / shear-wall speed (m/s)
  double stop_fraction = 0.7;  // stop after the peak once the stress falls below this share of it
  double bond_gap = 0.02;      // bonds join particles closer than this share of the mean diameter
  double max_strain = 0.05;    // hard stop (axial strain, or shear displacement / length)
  int record_every = 200;      // steps between curve points
  std::string cache_dir;       // sample cache ("" = none)
  int threads = 0;             // OpenMP threads inside the run (0 = current default)
};

void validate(const LabSettings& s);

// Writes field snapshots (VTK, PNG) of a state and returns the paths; given by the caller, so
// that the lab stays free of file output. label: "peak", "end".
using SnapshotHook = std::function<std::vector<std::string>(const Simulation&, const std::string& label)>;

// Per-type bond failure counts at one moment.
struct FailureCounts {
  std::int64_t tensile = 0, compressive = 0, tst = 0, cst = 0;
  std::int64_t total() const { return tensile + compressive + tst + cst; }
};

}  // namespace dem::lab
