#pragma once
// Snapshots for ParaView: VTK XML PolyData (.vtp), ASCII, one file each for the particles
// (points), the contacts and bonds (lines between the two centres) and the bond failures
// (points). Every file is written atomically: to a temporary file in the same folder, then
// renamed over the target, so a reader never sees half a file.
//
// Arrays (compression positive, SI units):
//   particles: PointData radius, velocity (3), angular_velocity, id, group (0 rock, 1 joint),
//              coordination (contacts with overlap > 0 or a bond), stress (9, row-major
//              xx xy 0 yx yy 0 0 0 0, see particle_stress.hpp), stress_xx, stress_yy,
//              stress_xy (symmetric part), stress_major, stress_minor, stress_mean,
//              major_direction (3, unit), minor_direction (3, unit)
//   contacts:  two points per line (the centre of i and the image of j next to it, so lines
//              across a periodic boundary keep their length); CellData i, j (particle ids),
//              fn, fs, m (total, on i), fn_bond, fs_bond, m_bond, overlap, bond_state
//              (0 none, 1 intact, 2 broken)
//   failures:  PointData type (1 tensile, 2 compressive, 3 TST, 4 CST), time, step, id_i,
//              id_j, f (stress ratio), fn, fs, m (bond forces at failure)
// Each file also holds FieldData TimeValue (s) and Step of the snapshot.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/atomic_file.hpp"
#include "engine/core/simulation.hpp"
#include "engine/fields/particle_stress.hpp"

namespace dem::fields {

// Time and step stamped into every file.
struct VtkStamp {
  double time = 0;
  std::int64_t step = 0;
};

// The documents themselves (no I/O). `stresses` is indexed like `p` (empty: zeros).
std::string particles_vtp(const Particles& p, const std::vector<Tensor2>& stresses,
                          const std::vector<ContactSnapshot>& contacts, const VtkStamp& stamp = {});
std::string contacts_vtp(const Particles& p, const std::vector<ContactSnapshot>& contacts, const VtkStamp& stamp = {});
std::string failures_vtp(const std::vector<BondFailure>& failures, const VtkStamp& stamp = {});

struct VtkOptions {
  std::optional<double> porosity;  // for the particle stress (unset: the sample's)
  bool wall_forces = true;         // include the walls' normal forces in the particle stress
};

struct VtkSnapshotPaths {
  std::string particles, contacts, failures;  // stem + "_particles.vtp", "_contacts.vtp", "_failures.vtp"
  std::vector<std::string> all() const { return {particles, contacts, failures}; }
};

// Writes the three files of the simulation's current state. The stem may include a folder,
// which must exist. Throws std::runtime_error naming the file that could not be written.
VtkSnapshotPaths write_snapshot_vtk(const Simulation& sim, const std::string& path_stem, const VtkOptions& options = {});

}  // namespace dem::fields
