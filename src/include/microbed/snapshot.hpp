#pragma once
// The one immutable picture of a running column that front ends (TUI, renderer) draw from.
// Data flows one way: core -> Snapshot -> (tui | render | files).
#include <cstdint>
#include <string>
#include <vector>

#include "microbed/measure.hpp"
#include "microbed/params.hpp"

namespace microbed {

struct Snapshot {
  Params params;
  double t_cycles = 0;              // simulation time, plate cycles
  double time_s = 0;                // simulation time, s
  double plate_z = 0, plate_v = 0;  // plate position (m) and velocity (m/s)
  double phase = 0;                 // ωt mod 2π
  int n_resting = 0;                // rods riding the plate
  std::vector<double> z, v;         // rod centres (m) and velocities (m/s), bottom to top
  // Running observables since the last reset (NaN when there is no sample yet), as Session computes them.
  double lambda = 0, lambda_err = 0, zbar = 0, zbar_err = 0, tau_d_f = 0, tau_d_f_err = 0, mean_energy = 0;
  double power_diss = 0;                  // W/kg since the last reset
  double tc_fraction = 0;                 // share of the collisions the TC guard made elastic
  double guard_dissipation_fraction = 0;  // share of the dissipation through the contact model
  double contact_time_fraction = 0;       // share of rod-time resting on the plate
  double lasting_engaged_fraction = 0;    // share of the time contact model lasting was engaged
  std::uint64_t samples = 0, collisions = 0, tc_elastic = 0;
  double collisions_per_s = 0;  // wall-clock rate of the Session's stepping (0 from make_snapshot)
  // How many times λ's and Z̄'s error bars are probably too small (Measurement::error_correlation_factor);
  // 0 while the run cannot tell yet (fewer than 2 batches, τ_D f not finite) and from make_snapshot.
  double err_factor = 0;
  Histogram v_hist, r_hist;  // PDF of v and of r since the last reset
};

// The column and the measurement's own numbers; Session::snapshot fills the rest (τ_D f, shares, rate).
Snapshot make_snapshot(const Engine& e, const Measurement* m = nullptr);

}  // namespace microbed
