#pragma once
// Snapshots for ParaView: VTK XML PolyData (.vtp), one file each for the particles (points), the
// contacts and bonds (lines between the two centres), the bond failures (points) and the walls
// (lines: the shear box or the platens). Arrays are written as ASCII or as raw appended binary
// (VtkEncoding; VTK's own default, exact and 40 to 45 % smaller); the small FieldData is
// ASCII in both. Every file is written atomically: to a temporary file in the same folder, then
// renamed over the target, so a reader never sees half a file. A run's snapshots are listed
// with their shear displacement as time in a .pvd collection (pvd_collection.hpp).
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
//   walls:     two points per wall (its end points now); CellData wall (index into
//              wall_names), normal_force (N, compression +), normal_stress (Pa), velocity (3),
//              displacement (3, since the wall was added), contacts
// Categories are integer codes with their names in a FieldData string array, index = code:
// particles group_names (rock, joint), contacts bond_state_names (none, intact, broken),
// failures type_names (none, tensile, compressive, TST, CST), walls wall_names.
// Each file also holds FieldData TimeValue (s) and Step of the snapshot, and the numbers of
// VtkStamp::values (the study stamps alpha_percent, seed and shear_displacement).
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

// Time and step stamped into every file, and any further numbers (FieldData, one tuple each).
struct VtkStamp {
  double time = 0;
  std::int64_t step = 0;
  std::vector<std::pair<std::string, double>> values;
};

// ascii: numbers as text (shortest round-trip form); binary: raw little-endian values in an
// <AppendedData encoding="raw"> block, each array preceded by its byte count (UInt64).
enum class VtkEncoding { ascii, binary };

// The documents themselves (no I/O). `stresses` is indexed like `p` (empty: zeros).
std::string particles_vtp(const Particles& p, const std::vector<Tensor2>& stresses,
                          const std::vector<ContactSnapshot>& contacts, const VtkStamp& stamp = {},
                          VtkEncoding encoding = VtkEncoding::ascii);
std::string contacts_vtp(const Particles& p, const std::vector<ContactSnapshot>& contacts, const VtkStamp& stamp = {},
                         VtkEncoding encoding = VtkEncoding::ascii);
std::string failures_vtp(const std::vector<BondFailure>& failures, const VtkStamp& stamp = {},
                         VtkEncoding encoding = VtkEncoding::ascii);
// `thickness` (m) turns the walls' forces into stresses.
std::string walls_vtp(const std::vector<Wall>& walls, double thickness, const VtkStamp& stamp = {},
                      VtkEncoding encoding = VtkEncoding::ascii);

struct VtkOptions {
  std::optional<double> porosity;  // for the particle stress (unset: the sample's)
  bool wall_forces = true;         // include the walls' normal forces in the particle stress
  VtkEncoding encoding = VtkEncoding::binary;
  std::vector<std::pair<std::string, double>> field_values;  // stamped into every file (VtkStamp::values)
};

struct VtkSnapshotPaths {
  // stem + "_particles.vtp", "_contacts.vtp", "_failures.vtp", "_walls.vtp" (empty: no walls)
  std::string particles, contacts, failures, walls;
  std::vector<std::string> all() const {
    std::vector<std::string> out = {particles, contacts, failures};
    if (!walls.empty()) out.push_back(walls);
    return out;
  }
};

// Writes the files of the simulation's current state (the walls' only if it has walls). The stem may include a folder,
// which must exist. Throws std::runtime_error naming the file that could not be written.
VtkSnapshotPaths write_snapshot_vtk(const Simulation& sim, const std::string& path_stem, const VtkOptions& options = {});

}  // namespace dem::fields
