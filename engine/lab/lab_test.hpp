#pragma once
// Settings shared by the virtual lab tests (uniaxial compression, Brazilian, direct shear):
// how fine, how fast and how long. docs/speed-accuracy.md measures what each costs and how far
// it is from converged: at these defaults the UCS peak is ~4% and the direct shear peak ~9%
// above the slowest-rate value; `dem converge choose` gives the cheapest settings inside a
// tolerance, which calibrate, study and `dem lab` use by default (campaigns/converged/).
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "common/schema.hpp"

namespace dem {
class Simulation;
}

namespace dem::lab {

// How the platens or shear walls move (engine/lab/loading_control.hpp).
enum class Loading : std::int64_t {
  fixed = 0,     // at loading_speed throughout
  adaptive = 1,  // up to speed_factor x loading_speed while no bond is near failure
  // As adaptive until the stress has dropped past the peak (below post_peak_share of it), then
  // at loading_speed to the end: the residual stage is rate dependent (docs/speed-accuracy.md).
  adaptive_to_peak = 2,
  // speed_factor x loading_speed while the specimen is elastic (its tangent stiffness over the
  // last calm_records points at least elastic_share of the stiffest so far), then loading_speed
  // to the end: the damage stage before the peak sets the strength's rate error.
  elastic_fast = 3,
  // loading_speed until the stress has dropped past the peak, then up to speed_factor x
  // loading_speed while the stage is stable: the curve's tangent over the last calm_records
  // points within (1 - elastic_share) of the stiffest tangent before the peak, either sign.
  // Up to the first speed-up the run is the fixed one, bit for bit.
  residual_fast = 4,
};

struct LabSettings {
  double dt_factor = 0.2;      // time step as a fraction of the critical step
  double local_damping = 0.7;  // PFC local damping
  double loading_speed = 0.05; // platen / shear-wall speed (m/s); the quasi-static speed
  double stop_fraction = 0.7;  // stop after the peak once the stress falls below this share of it
  double max_strain = 0.05;    // hard stop (axial strain, or shear displacement / length)
  int record_every = 200;      // steps between curve points
  Loading loading = Loading::fixed;
  double speed_factor = 8.0;       // adaptive: the largest speed over loading_speed
  double slow_utilisation = 0.9;   // adaptive: from here on (most loaded bond) at loading_speed
  double fast_utilisation = 0.6;   // adaptive: up to here at the largest speed
  int calm_records = 5;            // adaptive: records without a failure before it speeds up
  double elastic_share = 0.9;      // elastic_fast: tangent share of the stiffest below which damage began;
                                   // residual_fast: 1 - the share within which the stage is stable
};

const schema::Schema<LabSettings>& lab_settings_schema();
void validate(const LabSettings& s, std::string_view where = "lab");

// A loading control's name as lab.loading writes it ("fixed", "elastic_fast", ...), and the
// control of a name (InputError naming `where` and the allowed names otherwise): the schema's.
std::string to_string(Loading loading);
Loading parse_loading(std::string_view name, std::string_view where);

// Where a snapshot is taken: its label ("peak", "end", or "at_10pct" for the periodic ones of
// RunContext::snapshot_every) and the test's abscissa there (shear displacement in m, or strain).
struct SnapshotPoint {
  std::string label;
  double x = 0;
  bool periodic = false;  // one of the snapshot_every ones (the hook may write less for them)
};

// Writes field snapshots (VTK, PNG) of a state and returns the paths; given by the caller, so
// that the lab stays free of file output.
using SnapshotHook = std::function<std::vector<std::string>(const Simulation&, const SnapshotPoint&)>;

// A point of a test's curve as it is reached: the test's abscissa (strain or displacement),
// its stress, and the bond failures so far. May throw to stop the run (an interrupt).
struct ProgressPoint {
  double x = 0, stress = 0;
  std::int64_t failures = 0;
};
using ProgressHook = std::function<void(const ProgressPoint&)>;

// Checkpoints of a long test (the direct shear): offered at every curve point, resumed from at
// the start. A run resumed from a checkpoint gives the bits of one that never stopped. Tests
// that finish in seconds offer none and ignore `resume`.
struct CheckpointHooks {
  std::function<bool()> due;                  // asked at each curve point: save one now?
  std::function<void(std::string)> save;      // the encoded state of the test at this point
  std::string resume;                         // an encoded state to resume from ("" = from the start)
  std::function<void(double x, std::int64_t step)> resumed;  // told where a resumed run goes on from
  bool offered() const { return due && save; }
};

// A checkpoint that cannot be resumed (cut, foreign, or of other inputs): start from zero.
struct CheckpointRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// How a run is executed, as opposed to what it computes: none of these change a result.
struct RunContext {
  int threads = 1;            // threads inside the run (the simulation's parallel regions)
  std::string cache_dir;      // sample cache ("" = none)
  SnapshotHook snapshot;      // field snapshots, if any
  double snapshot_every = 0;  // direct shear: a snapshot also every this share of the strain limit (0: peak and end only)
  ProgressHook progress;      // progress reports, if any
  CheckpointHooks checkpoint; // checkpoints, if any
};

// Per-type bond failure counts at one moment, with the paper's two types (section 4, Figs 4
// and 9): TST = every failure on the tension side (tensile, f = 1, and TST), CST = every
// failure on the compression side (compressive, f = 0, and CST).
struct FailureCounts {
  std::int64_t tensile = 0, compressive = 0, tst = 0, cst = 0;
  std::int64_t total() const { return tensile + compressive + tst + cst; }
  std::int64_t tension_side() const { return tensile + tst; }
  std::int64_t compression_side() const { return compressive + cst; }
};

}  // namespace dem::lab
