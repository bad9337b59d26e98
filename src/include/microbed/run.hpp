#pragma once
// The measurement protocol (docs/PHYSICS.md, "Protocol") for one parameter point, and its result.
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "microbed/engine.hpp"
#include "microbed/measure.hpp"

namespace microbed {

// A run warns when its error bars are estimated to be this many times too small (error_correlation_factor).
inline constexpr double kErrorCorrelationWarn = 1.5;

struct RunResult {
  Params params;
  double lambda = 0, lambda_err = 0, zbar = 0, zbar_err = 0, zcm_d = 0;
  double tau_d_f = 0, tau_d_f_err = 0, mean_energy = 0, power_in = 0, power_diss = 0;
  double mean_r = 0, mean_r_pair = 0, mean_r_plate = 0;
  std::uint64_t collisions = 0, pair_collisions = 0, plate_collisions = 0, stack_collisions = 0;
  std::uint64_t tc_elastic = 0, resting_events = 0, merges = 0, samples = 0, warmup_collisions = 0;
  double tc_elastic_fraction = 0, contact_time_fraction = 0;
  // Share of the dissipated energy that went through the contact model's own paths (merges, landings that
  // ended in rest, bounces on the resting stack), and its parts (J/kg over the measurement).
  double guard_dissipation_fraction = 0, d_merge = 0, d_rest = 0, d_stack = 0;
  // Share of the measurement during which contact model lasting was engaged (0: pure TC throughout).
  double lasting_engaged_fraction = 0;
  std::uint64_t lasting_switched_on = 0,
                lasting_switched_off = 0;  // times it switched on / off (measurement)
  double sim_time_s = 0, wall_s = 0, collisions_per_s = 0;
  double worst_ledger_error = 0;
  // The plate's work from impulses over the measurement (J/kg; power_in is it over the duration), and the
  // ledger E(end) - E(start) - (plate_work - D_pair - D_plate): zero to round-off (J/kg).
  double plate_work = 0, ledger_residual = 0;
  // Length of the batches behind the error bars (cycles), and the factor by which those error bars are
  // estimated to be too small if the column's state stays correlated over τ_D f (correlation_error_factor).
  double batch_cycles = 0, error_correlation_factor = 1;
  std::vector<std::string> warnings;         // e.g. the guard or the contact model dominates
  std::shared_ptr<Measurement> measurement;  // histograms, r sequence, time series
  bool stopped = false;                      // RunOptions::stop ended the run early (not a complete result)
  nlohmann::json to_json() const;            // every field of `run --json`, with `params`
};

// Progress callback: fraction done in [0,1] and a short phase label ("warmup", "measure").
using Progress = std::function<void(double fraction, const char* phase)>;

class Session;

struct RunOptions {
  bool keep_sequence = false;  // keep the r sequence (for .npy output and spectra)
  bool keep_series = false;    // keep the sample time series
  Progress progress;           // called now and then (may be empty)
  // Exports (run --trajectory, --events): called after every sample of the measurement; observers of
  // every collision (second: from the start of the warm-up); polled between samples and warm-up chunks:
  // true stops the run early (SIGINT), its result then has `stopped` set.
  std::function<void(const Session&)> on_sample;
  std::vector<std::pair<CollisionObserver*, bool>> observers;
  std::function<bool()> stop;
  // Checkpoints (run --save-state, --checkpoint-every): `checkpoint` is called with the Session at
  // positions from which the protocol resumes exactly (continue_protocol): between two warm-up chunks,
  // and in the measurement just after a sample (grid index k: the samples 0..k-1 are taken, the engine
  // stands at sample k-1's time). With checkpoint_every > 0 (cycles of the engine's clock, the warm-up
  // included): once at the start, then at the first such position at or after every multiple of
  // checkpoint_every cycles. Always at the end: after the last sample, before the final advance to
  // t0 + cycles (so that a continuation with more cycles takes the uninterrupted run's path). Not called
  // after `stop` ended the run.
  std::function<void(const Session&)> checkpoint;
  double checkpoint_every = 0;
};

// Warm-up to warmup·N collisions, align to the next whole cycle, measure for `cycles` cycles with
// samples_per_cycle samples per cycle. Throws std::invalid_argument for invalid params and
// ValidationError when the validating mode finds a violation.
RunResult run_protocol(const Params& p, const RunOptions& opt = {});
// The rest of the protocol for a Session at one of the positions above (a fresh Session, or one restored
// from a checkpoint), measuring up to its params().cycles: run_protocol(p, opt) is this on Session(p).
// A checkpoint of a run of T1 cycles restored with cycles T1 + T2 gives bit for bit the run of T1 + T2
// cycles (tests/core_checkpoint.cpp). Sets the Session's sample limit to cycles · samples_per_cycle.
RunResult continue_protocol(Session& s, const RunOptions& opt = {});

// JSON of every parameter actually used, derived ω, f, v_c, A0 (m), g (m/s²) included.
nlohmann::json params_to_json(const Params& p);

}  // namespace microbed
