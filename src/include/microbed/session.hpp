#pragma once
// One column and its measurement protocol: the only place where the protocol (warm-up, alignment to a
// whole plate cycle, sampling on the cycle grid) is written down and where the observables (λ, Z̄, τ_D f
// with their errors, the guard's and the contact model's shares, collisions per second) are computed.
// `run`, `sweep`/`figures` (through run_protocol), `render frames|spacetime` and the dashboard drive a
// Session; none of them calls Engine::advance_* for the protocol or recomputes an observable.
//
// The protocol (docs/PHYSICS.md, "Protocol"):
//   1. warm_up(): warmup·N collisions (in chunks of the caller's choice: progress, wall limits);
//   2. begin_measurement(): on to the next whole plate cycle t0; counters restart; the Measurement
//      observes every collision from there;
//   3. advance_to(t): on to t (cycles), taking a sample at every grid time t0 + k/samples_per_cycle on the
//      way (at most sample_limit samples; run_protocol's limit is cycles·samples_per_cycle).
// A live front end may skip 1 (SessionOptions::warm_up = false), change parameters (reconfigure) and
// restart the statistics (reset_statistics) at any time; the sample grid then continues from the
// current time.
//
// Bit-identity: run_protocol through a Session calls the engine exactly as the protocol always has
// (the determinism hash test and `run --json` on the presets check it): advance_to(t) with t on the grid
// does not call the engine a second time for t.
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "microbed/engine.hpp"
#include "microbed/measure.hpp"
#include "microbed/run.hpp"
#include "microbed/snapshot.hpp"

namespace microbed {

struct SessionOptions {
  bool keep_sequence = false;  // keep the r sequence (for .npy output and spectra)
  bool keep_series = false;    // keep the sample time series
  bool warm_up = true;         // false: the measurement starts at t = 0 (a live column)
  // Samples taken at most by advance_to (run_protocol: cycles·samples_per_cycle); unlimited by default.
  std::uint64_t sample_limit = std::numeric_limits<std::uint64_t>::max();
};

// The observables of the measurement so far (NaN where there is no sample or no dissipation yet).
// `duration_s` is the measured duration they refer to (the protocol's cycles·period at the end of a run,
// the time since the last statistics restart for a live column).
struct Observables {
  double lambda = 0, lambda_err = 0, zbar = 0, zbar_err = 0, zcm_d = 0;
  double mean_energy = 0, power_in = 0, power_diss = 0, tau_d_f = 0, tau_d_f_err = 0;
  double tc_elastic_fraction = 0, contact_time_fraction = 0;
  double guard_dissipation_fraction = 0, lasting_engaged_fraction = 0;
  double duration_s = 0;
  std::uint64_t samples = 0, collisions = 0;
};

class Session {
 public:
  using Clock = std::chrono::steady_clock;
  // Throws std::invalid_argument if p is invalid (the Engine does).
  explicit Session(const Params& p, const SessionOptions& o = {});
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const Params& params() const { return e_->params(); }
  const SessionOptions& options() const { return opt_; }
  const Engine& engine() const { return *e_; }
  const Measurement& measurement() const { return *m_; }

  // 1. Warm-up: up to `max_collisions` more of the warmup·N collisions. Returns true when the warm-up
  // is over: the count reached, or nothing left to happen (a resting column, Γ < 1).
  bool warm_up(std::uint64_t max_collisions);
  std::uint64_t warmup_target() const { return warm_target_; }
  std::uint64_t warmup_collisions() const { return warm_done_; }
  // 2. To the next whole plate cycle (when the warm-up ran), counters restart, the measurement starts.
  void begin_measurement();
  bool measuring() const { return measuring_; }
  double measure_start() const { return t0_; }  // cycles
  // 3. To t (cycles), sampling on the grid on the way. Before begin_measurement: the engine alone.
  void advance_to(double t_cycles);
  // The next grid time (cycles) and its index on the grid (= samples taken when the statistics never
  // restarted).
  double next_sample_time() const;
  std::uint64_t grid_index() const { return k_; }
  // One event (the dashboard's single step); the sample grid then continues from the new time.
  void step_event();
  // Called after every sample (e.g. the dashboard's space-time trace, a trajectory); may be empty.
  std::function<void(const Session&)> on_sample;
  // Another observer of every collision (an event log), beside the measurement; from the start of the
  // warm-up when `during_warmup`, else from begin_measurement(). Not owned; must outlive the Session's use.
  void add_observer(CollisionObserver* o, bool during_warmup);

  // Live controls. New parameters (Engine::reconfigure; restart_column: back to the initial column
  // with p.seed); the statistics restart. Throws std::invalid_argument (nothing changed) when p is bad.
  void reconfigure(const Params& p, bool restart_column);
  // The counters and the measurement restart now; the sample grid continues.
  void reset_statistics();
  double stats_since_s() const { return stats_t0_s_; }
  double stats_since_cycles() const { return stats_t0_cycles_; }
  // Collisions since the Session began (warm-up and every statistics restart included).
  std::uint64_t total_collisions() const { return coll_base_ + e_->counters().collisions; }

  // The protocol's sample limit (run --resume measures longer than the run it continues).
  void set_sample_limit(std::uint64_t n) { opt_.sample_limit = n; }

  // Checkpoints (checkpoint.cpp; save_checkpoint/load_checkpoint are the way in): the protocol position,
  // the engine and the measurement. load_state() expects a Session built from the stored parameters and
  // options; the observers (add_observer, on_sample) are the caller's to attach again.
  void save_state(ckpt::Writer& w) const;
  void load_state(ckpt::Reader& r);

  // Observables over `duration_s` of measurement (default: the time since the statistics restarted).
  Observables observables(double duration_s = -1) const;
  // The result of a finished protocol run (observables over cycles·period, warnings); wall_s is the
  // caller's wall time of the whole run.
  RunResult result(double wall_s) const;
  // The picture front ends draw: the column, the running observables, collisions per wall second
  // (between snapshots at least 0.5 s apart; 0 until then).
  Snapshot snapshot() const;

 private:
  void sync_grid();
  void attach_observers();  // the engine's observer for the current phase
  struct Fanout : CollisionObserver {
    std::vector<CollisionObserver*> to;
    void on_collision(const Collision& c) override {
      for (CollisionObserver* o : to) o->on_collision(c);
    }
  };
  Fanout fanout_;
  std::vector<std::pair<CollisionObserver*, bool>> extra_;
  void meter_rate() const;  // at snapshot(): nothing on the stepping path reads the clock

  SessionOptions opt_;
  std::unique_ptr<Engine> e_;
  std::shared_ptr<Measurement> m_;
  std::uint64_t warm_target_ = 0, warm_done_ = 0;
  bool measuring_ = false;
  double t0_ = 0;        // cycles: start of the sample grid
  std::uint64_t k_ = 0;  // grid index of the next sample, at t0_ + k_/samples_per_cycle
  double stats_t0_s_ = 0, stats_t0_cycles_ = 0;
  std::uint64_t coll_base_ = 0;
  // Rate meter (wall clock), updated by snapshot() over >= 0.5 s.
  mutable Clock::time_point rate_wall_;
  mutable std::uint64_t rate_coll_ = 0;
  mutable double coll_per_s_ = 0;
};

}  // namespace microbed
