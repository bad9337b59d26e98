#pragma once
// What the simulation thread publishes to the UI, ~25 times per wall second: an immutable Snapshot
// plus the short histories the dashboard plots (space-time trace, observables against time) and the
// runner's state. The UI only ever reads a shared_ptr<const Frame>.
#include <cstdint>
#include <string>
#include <vector>

#include "microbed/snapshot.hpp"

namespace microbed::tui {

// Rod heights at one sample time (for the space-time strip).
struct TraceSample {
  double t_cycles = 0;
  double time_s = 0;                // s since the column's start
  double plate_z = 0, plate_v = 0;  // m, m/s
  std::vector<double> z;            // m, bottom to top
  std::vector<double> v;            // m/s (for the trajectory `w` saves)
};

// Running observables at one moment (for the time series), NaN where not yet defined.
struct SeriesPoint {
  double t_cycles = 0;
  double lambda = 0, lambda_err = 0, zbar = 0, zbar_err = 0, tau_d_f = 0;
  // τ_D f's error from the paired batch means of <E> and P_diss (Measurement::tau_rel_err, as `microbed
  // run`), falling back to <E>'s error alone while there are too few batches; and <E>'s error alone (P_diss
  // exact).
  double tau_d_f_err = 0, tau_d_f_err_energy = 0;
  // How many times λ's and Z̄'s error bars are probably too small (correlation_error_factor of the batches'
  // length against τ_D f; large early in a run, when the batches are short).
  double err_factor = 1;
  bool err_known = false;  // whether err_factor is an estimate (2 batches or more, τ_D f finite)
};

// One column of a comparison (`explore --compare`): its law, picture and histories.
struct ColumnFrame {
  std::string label;  // the law ("random:auto" for λ_rand made live)
  Snapshot snap;
  std::vector<TraceSample> trace;
  std::vector<SeriesPoint> series;
  double coll_per_s = 0;  // collisions per wall second
  bool waiting = false;   // random:auto before the VDRC column has its PDF of r
  std::string note;       // e.g. "P(r) from 4000 VDRC collisions"
};

struct Frame {
  Snapshot snap;
  std::vector<TraceSample> trace;   // oldest first, at sample times
  std::vector<SeriesPoint> series;  // oldest first, decimated when long
  double stats_since_cycles = 0;    // time of the last statistics reset
  std::uint64_t stats_epoch = 0;    // bumps at every statistics reset
  double p_diss = 0;                // W/kg since the reset
  double tc_fraction = 0;           // TC-elastic collisions / collisions since the reset
  bool paused = false;
  double speed = 0;              // target cycles per wall second; <= 0: as fast as possible
  bool lagging = false;          // the engine cannot keep up with the target speed
  double cycles_per_s = 0;       // measured simulated cycles per wall second
  std::string message;           // last change / error, shown on the message line
  std::uint64_t message_id = 0;  // bumps whenever message changes
  std::uint64_t frame_id = 0;
  std::string error;  // the engine failed (ValidationError etc.); it is paused
  // Compare mode: one entry per law in order (empty with one column); `snap`, `trace` and `series` above
  // are then the selected column's.
  std::vector<ColumnFrame> cols;
  int selected = 0;
  // Recording (R): frames written so far into rec_dir.
  bool recording = false;
  std::uint64_t rec_frames = 0;
  std::string rec_dir;
};

}  // namespace microbed::tui
