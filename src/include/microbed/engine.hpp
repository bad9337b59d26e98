#pragma once
// The event-driven engine for a column of N hard rods on a sinusoidally vibrating plate.
//
// State is kept lazily: each free rod stores a reference (z, v, t) and is evaluated at any time by
// free flight; a collision touches only the rods involved and re-predicts at most four event slots
// (O(log N) each in the block-minimum scheduler of long columns). Rods resting on the plate (the "resting
// stack", rods 0..n_rest-1) ride the plate rigidly: see docs/MODEL.md and docs/PHYSICS.md §4.
//
// Time is stored relative to an epoch that is a whole number of plate cycles; the epoch is moved
// forward every kRebaseCycles cycles, so the plate phase ωt is never evaluated at a huge argument.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "microbed/fastmath.hpp"
#include "microbed/laws.hpp"
#include "microbed/memory.hpp"
#include "microbed/params.hpp"
#include "microbed/scheduler.hpp"

namespace microbed {

enum class EventKind : std::uint8_t {
  None,
  Pair,     // rod-rod collision between two free rods
  Plate,    // rod 0 hits the plate
  Stack,    // a free rod lands on the top of the resting stack (rod-rod, the stack rides the plate)
  Release,  // the resting stack leaves the plate (sin ωt = 1/Γ, rising)
  Search,   // a refinement step of the plate root search (no collision)
};

// One collision as observers see it.
struct Collision {
  EventKind kind;   // Pair, Plate or Stack
  int i;            // lower rod (Pair, Stack: the rod below is i-1 for Stack), rod index
  double t_cycles;  // time in plate cycles since the start
  double v_rel;     // |relative normal speed| at impact, m/s
  double r;         // restitution applied (1 if TC-elastic); 0 for a landing that came to rest
  bool tc_elastic;  // the TC guard made it elastic
  bool rested;      // it ended in resting contact or a sticky merge (r is then the effective 0)
  double v_below;   // just before the impact: velocity of the lower body (plate, resting stack or rod i), m/s
  double v_above;   // and of the upper rod (i + 1 for Pair, i for Plate and Stack), m/s
};

class CollisionObserver {
 public:
  virtual ~CollisionObserver() = default;
  virtual void on_collision(const Collision& c) = 0;
};

struct Counters {
  std::uint64_t events = 0;        // every processed event, search steps included
  std::uint64_t collisions = 0;    // pair + plate + stack
  std::uint64_t pair = 0;          // free rod-rod
  std::uint64_t plate = 0;         // rod-plate
  std::uint64_t stack = 0;         // rod on the resting stack (counted as rod-rod)
  std::uint64_t tc_elastic = 0;    // collisions the TC guard made elastic
  std::uint64_t resting = 0;       // landings that ended in resting contact
  std::uint64_t sticky = 0;        // free pairs merged in lasting contact
  std::uint64_t releases = 0;      // release events of the resting stack
  std::uint64_t search_steps = 0;  // conservative-advancement steps of the plate search
  std::uint64_t lookahead = 0;     // pair events that found the next event ahead (long columns only)
  double w_plate_net = 0;          // net work of the plate (incl. on resting rods), J/kg
  // Work of the base from impulses, J/kg: J·V at every impact with the plate or the resting stack (J the
  // velocity change of each rod of the body, V the base's velocity), the work of the contact force on the
  // rods that rested (committed at their release) and the round-off gap a landing that rests closes. It
  // uses no dissipation formula, so E(end) - E(start) = plate_work - D_pair - D_plate checks all of them
  // (Engine::plate_work, Engine::ledger_residual; docs/PHYSICS.md §7).
  double w_plate_impulse = 0;
  double d_pair = 0;   // dissipated in rod-rod collisions (free pairs), J/kg
  double d_plate = 0;  // dissipated against the plate and the resting stack, J/kg
  // The parts of d_pair + d_plate that went through the contact model's own paths, J/kg:
  double d_merge = 0;             // merges of free bodies into clusters (part of d_pair)
  double d_rest = 0;              // landings that ended in rest (part of d_plate)
  double d_stack = 0;             // bounces on the resting stack (part of d_plate)
  double rest_time_rods = 0;      // ∫ n_rest dt, rod·s (committed part)
  double lasting_time_s = 0;      // time with contact model lasting engaged (the windows it was on in), s
  std::uint64_t lasting_on = 0;   // times contact model lasting switched on
  std::uint64_t lasting_off = 0;  // ... and off
};

class ValidationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Test-only fault injection, compiled in only with -DMICROBED_FAULT_INJECTION (tests, the sanitize preset;
// never the release preset, whose event loop has no trace of it). Each fault corrupts one event the way a
// bug would, so the tests can show the validating mode catches it (tests/fault_injection.cpp,
// tests/e2e/core_validate_faults.sh):
//   MissedRoot    a due collision with the base is skipped (the search goes on 1e-3 cycles later)
//   SwappedOrder  the base slot is re-keyed to a time before the event just processed
//   LedgerNudge   the top rod's velocity is changed by 1 % (plus 1e-3 sqrt(g d)) with no ledger entry
//   BelowPlate    rod 0 is moved 1e-6 m below the plate
//   PlateDissipation  the dissipation of one collision with the base is counted 1 % too large
//   Stall         from then on the base event is re-keyed to the current time after every event (a Zeno loop)
enum class Fault : std::uint8_t {
  None,
  MissedRoot,
  SwappedOrder,
  LedgerNudge,
  BelowPlate,
  PlateDissipation,
  Stall
};
#ifdef MICROBED_FAULT_INJECTION
inline constexpr bool kHaveFaultInjection = true;
#else
inline constexpr bool kHaveFaultInjection = false;
#endif

class Engine {
 public:
  static constexpr int kRebaseCycles = 64;

  // Throws std::invalid_argument (all problems, one per line) if p is invalid.
  explicit Engine(const Params& p);

  const Params& params() const { return p_; }
  // New parameters. The rods keep their state when N is unchanged (positions are kept, the stack is
  // released), otherwise the column is re-initialised. Counters restart.
  void reconfigure(const Params& p);
  // The initial stacked column with small random velocities (docs/PHYSICS.md §5), at t = 0.
  void reset(std::uint64_t seed);

  // Put every rod in free flight at (z, v) at time t (plate cycles since the start). The rods must be
  // ordered, not overlap and lie on or above the plate; throws std::invalid_argument otherwise.
  // Counters restart; TC memories and clusters are cleared.
  void set_state(double t_cycles, const std::vector<double>& z, const std::vector<double>& v);

  // Process the next event (collision, release or search step). Returns its kind.
  EventKind step();
  // Process every event up to time t (plate cycles since the start); the clock then reads t.
  void advance_to_cycles(double t_cycles);
  // Process events until `count` more collisions have happened.
  void advance_collisions(std::uint64_t count);

  double time_cycles() const;  // current time, plate cycles since the start
  double time_s() const;       // current time, s
  // Whole cycles before the origin of the stored times (a multiple of kRebaseCycles, moved forward as the
  // clock passes a block): the Python module's chunked advance keeps its stops off the rebase points.
  std::int64_t epoch_cycles() const { return epoch_; }
  int n() const { return p_.n; }
  int n_resting() const { return n_rest_; }
  // Positions (m) and velocities (m/s) of every rod at the current time.
  void state(std::vector<double>& z, std::vector<double>& v) const;
  double plate_z() const;      // m
  double plate_v() const;      // m/s
  double plate_phase() const;  // ωt mod 2π, rad
  // Total energy per unit mass, Σ v²/2 + g z_i*, at the current time (J/kg).
  double energy() const;
  // Net plate work including the work done so far on the rods resting now (J/kg).
  double plate_work_net() const;
  // The plate's work from impulses (Counters::w_plate_impulse) including the work done so far on the rods
  // resting now (J/kg), since the counters were last reset.
  double plate_work() const;
  // E(now) - E(start) - (plate_work - D_pair - D_plate), J/kg: zero to round-off; the validating mode checks
  // it after every event.
  double ledger_residual() const;
  // ∫ n_rest dt up to now, rod·s.
  double rest_time_rods() const;
  const Counters& counters() const { return c_; }
  void reset_counters();

  void set_observer(CollisionObserver* o) { obs_ = o; }
  void set_validate(bool on) { p_.validate = on; }
  // Allow the lookahead of long columns (the default). A speed setting only: a run is the same bit for
  // bit either way (tests/core_scheduler_large.cpp).
  void set_lookahead(bool on) {
    allow_lookahead_ = on;
    update_lookahead();
  }
  // Run every invariant check now; throws ValidationError with a description.
  void check_invariants() const;
  // Largest relative energy-ledger error seen by the validating mode.
  double worst_ledger_error() const { return worst_ledger_; }
  // Checkpoints (checkpoint.cpp, outside the event loop): everything that changes as the column runs, to
  // the last bit; load_state() into an Engine built from the same parameters restores it exactly (the
  // derived constants and the law's tables are the constructor's). The observer is not part of it.
  void save_state(ckpt::Writer& w) const;
  void load_state(ckpt::Reader& r);
  // Read-only views for tests that check the engine against an independent implementation: the time since
  // rod i's last collision (s, +inf before its first), whether rods i and i+1 are bonded into one cluster,
  // whether contact model lasting is engaged now.
  double since_last_collision_s(int i) const;
  bool bonded_above(int i) const;
  bool lasting_engaged() const { return lasting_on_; }

#ifdef MICROBED_FAULT_INJECTION
  // Arm one fault: it corrupts the first event at which it applies, from the `at`-th event after this
  // call on (events counted from 1, search steps included). Fault::None disarms.
  void inject_fault(Fault f, std::uint64_t at);
  // The event (counted as above) the fault was injected at, 0 while it has not fired; its time in cycles.
  std::uint64_t fault_fired_event() const {
    return fault_.fired;
  }
  double fault_fired_cycles() const {
    return fault_.fired_cycles;
  }
  static Fault parse_fault(const std::string& name);  // missed-root, swapped-order, ledger, below-plate
#endif

 private:
  // Everything the hot path reads about a rod in one record (a collision touches rods i-1..j+1: one or
  // two cache lines at any N).
  struct Rod {
    double z = 0, v = 0, t = 0;  // reference state: position (m), velocity (m/s) at time t (s since epoch)
    double t_last = -std::numeric_limits<double>::infinity();  // time of its last collision (TC guard)
    std::uint8_t same = 0;                                     // collisions of the rod at the instant t_last
    // Time spanned by the rod's current chain of collisions each within t_c of its previous one, in units of
    // t_c (0 after a collision that was not within t_c): contact model lasting's measure of a lasting
    // contact.
    float span = 0;
    std::uint8_t chain = 0;  // collisions in that chain (saturating at 255)
    std::uint8_t bond = 0;   // rods k and k+1 move as one rigid cluster (stored on rod k)
  };
  // Slots of the scheduler: 0 = base event of the lowest free rod (plate or stack top),
  // 1 = release of the resting stack, 2 + k = pair (k, k+1).
  static constexpr int kBase = 0, kRelease = 1, kPair0 = 2;

  double zat(int i, double t) const;
  double vat(int i, double t) const;
  // Free flight only (the rod is not in the resting stack): no branch.
  double zfree(int i, double t) const {
    const Rod& r = rods_[i];
    const double dt = t - r.t;
    return r.z + dt * (r.v - 0.5 * g_ * dt);
  }
  double vfree(int i, double t) const {
    return rods_[i].v - g_ * (t - rods_[i].t);
  }
  void set_free(int i, double t, double z, double v) {
    Rod& r = rods_[i];
    r.z = z;
    r.v = v;
    r.t = t;
  }
  void clear_contacts() {
    for (auto& r : rods_) {
      r.t_last = -std::numeric_limits<double>::infinity();
      r.same = 0;
      r.span = 0;
      r.chain = 0;
      r.bond = 0;
    }
  }
  fastmath::SinCos plate_sincos(double ph) const;
  double plate_z_at(double t) const;
  double plate_v_at(double t) const;
  double pair_time(int k) const;  // predicted time of pair (k, k+1), or +inf
  // The same for two free, unbonded rods at time t (no branch on the data: the sign of the closing
  // speed is a coin toss), and from the rods' positions and velocities at t.
  double pair_time_free(int k, double t) const {
    return contact_time(t, zfree(k, t), vfree(k, t), zfree(k + 1, t), vfree(k + 1, t));
  }
  static double contact_time(double t, double z_lo, double v_lo, double z_hi, double v_hi) {
    const double dv = v_lo - v_hi;
    const double tt = t + std::max(z_hi - z_lo - kD, 0.0) / dv;
    return dv > 0 ? tt : std::numeric_limits<double>::infinity();
  }
  void schedule_pair(int k);
  void schedule_base_from(double t_from);  // start a base search at t_from (a time with F > 0)
  void schedule_release();
  double next_phase_time(double phase) const;  // first t >= now with ωt ≡ phase (mod 2π)
  double next_phase_time_from(double t0, double phase) const;
  // Evaluate the base gap of the lowest free rod at t: true when a collision is due at t, otherwise
  // pr->next is a guaranteed lower bound of the next root (see the top of engine.cpp).
  struct BaseProbe {
    double zb, vb, V, F, dF, ddF;  // rod position, velocity, base velocity; gap and its derivatives
    double sphi, cphi;             // sin and cos of the plate phase (set by the probes that evaluate it)
    double next;                   // when no collision is due: lower bound of the next root
  };
  // Height of rod b (the lowest free rod, at zb) above the highest point its base ever reaches.
  double ceiling_height(int b, double zb) const {
    return zb - (0.5 * kD + b * kD) - a0_;
  }
  bool base_probe(double t, BaseProbe* pr) const;
  bool base_decide(double t, double H, BaseProbe* pr) const;
  double safe_step(double F, double dF) const;
  double ceiling_step(double H, double v) const;
  EventKind do_base(double t);
  void do_pair(int k, double t);
  void do_release(double t);
  int cluster_bottom(int i) const;          // lowest rod of the free body containing rod i
  int cluster_top(int i) const;             // highest rod of the free body containing rod i
  void dissolve(int lo, int hi, double t);  // break the bodies in [lo, hi] into free rods
  void rebase();
  void resize_scheduler();  // one slot per event of the current N (all kNever)
  void update_lookahead() {
    lookahead_ = allow_lookahead_ && !sched_.linear() && sched_.slots() >= kLookaheadMinSlots;
  }
  void shift_epoch(std::int64_t cycles);  // move the time origin forward by whole cycles
  enum class Guard : std::uint8_t { None, Instant, Lasting };
  Guard guard(int i, double t) const;  // the TC guard's test for rod i at time t
  void touch(int i, double t);         // record a collision of rod i at time t
  double restitution(double v_rel, double t, int a, int b, bool& tc, bool& lasting);
  double rod_energy(int i, double t) const;
  void validate_after(double t) const;
  void check_progress(double t) const;  // the validating mode's bound on events at one instant

  Params p_;
  double g_, a0_, omega_, period_, aw_, aw2_, m_bound_, vc_, tc_, v_rest_;
  double release_phase_, landing_phase_;  // asin(1/Γ) and π - asin(1/Γ) (Γ > 1), rad
  double k3_;             // A0ω³/6: bound of the plate's Taylor remainder after the s² term, per s³
  double inv_omega_ = 0;  // 1/ω (0 for a still plate)
  Contact contact_ = Contact::Lasting;
  float lasting_span_ = 8;  // contact model lasting: the span (units of t_c) that makes a contact lasting
  double inv_tc_ = 0;       // 1/t_c (0 without a guard)
  int lasting_count_ =
      32;  // contact model lasting: the chain length (collisions) that makes a contact lasting
  // Contact model lasting engages only while the column collides faster than pure TC can get through: the
  // rate over the last window of at least one cycle, in collisions per rod per cycle, above lasting_rate_
  // switches it on (as soon as the open window holds lasting_rate_ collisions per rod), below
  // lasting_off_rate_ off (checked on flagged collisions only, the only ones it acts on).
  double lasting_rate_ = 3e5, lasting_off_rate_ = 30;
  bool lasting_on_ = false;
  double win_t0_ = 0;         // start of the rate window, s since epoch
  std::uint64_t win_c0_ = 0;  // collisions at its start
  int low_windows_ = 0;       // consecutive windows below the off rate with no rod resting
  static constexpr int kLastingOffWindows = 3;
  void lasting_window(double t);  // close the window if a cycle has passed; switch lasting on or off
  bool rest_tc_ = true;           // resting rule tc (else: only the round-off floor)
  bool fast_trig_ = true;         // fastmath::sincos for the plate (else libm)
  RestitutionLaw law_;
  Rng rng_;
  std::vector<Rod, BigAllocator<Rod>> rods_;
  std::vector<double> e_join_;  // energy of each resting rod when it came to rest
  int n_rest_ = 0;
  double rest_since_ = 0;  // when n_rest_ last changed (s since epoch)
  Scheduler sched_;
  std::int64_t epoch_ = 0;  // whole cycles before the time origin of the stored times
  double now_ = 0;          // s since epoch
  std::uint32_t search_steps_since_hit_ = 0;
  Counters c_;
  double e_start_ = 0;  // energy when the counters were last reset
  mutable double worst_ledger_ = 0;
  mutable double last_event_t_ = 0;
  // The validating mode's progress check: events within one instant (a Zeno loop stops the clock while every
  // other invariant holds) are bounded by kMaxEventsAtInstant + kMaxEventsAtInstantPerRod · N.
  static constexpr std::uint64_t kMaxEventsAtInstant = 10000, kMaxEventsAtInstantPerRod = 100;
  mutable double instant_t_ = 0;
  mutable std::uint64_t instant_events_ = 0;
  // advance_to_cycles' target (s since epoch) while it steps: the base search's fused steps never go past
  // it, so the clock is never moved beyond the time a caller asked for.
  double horizon_ = std::numeric_limits<double>::infinity();
  CollisionObserver* obs_ = nullptr;
  // Lookahead in do_pair: only for columns whose rods and keys outgrow the core's caches (below that a
  // cache miss is cheaper than the extra search), and only while it has been paying (la_score_, a
  // saturating count of the recent events for which it was useful minus those for which it was not).
  static constexpr int kLookaheadMinSlots = 1 << 16, kLookaheadOn = 32, kLookaheadMax = 63;
  bool allow_lookahead_ = true, lookahead_ = false;
  int la_score_ = 0;
#ifdef MICROBED_FAULT_INJECTION
  struct FaultState {
    Fault kind = Fault::None;
    std::uint64_t at = 0, seen = 0, fired = 0;
    double fired_cycles = 0;
    double d_plate_before = 0;  // Counters::d_plate before the current event
  } fault_;
  void fault_from_env();                      // MICROBED_FAULT=KIND@EVENT arms a fault (run --validate)
  bool fault_skip_event(int slot, double t);  // before an event: true if the fault replaces it
  void fault_after_event();                   // after an event, before the validating mode looks
#endif
};

// Scenario builders shared by tests, benchmarks, the TUI and the renderer.
namespace scenario {
Params paper_default();  // N=10, VDRC, ε=0.92, Γ=10, 1e-4 g, A0=d
Params single_rod(Law law, double r, double gamma, double g_scale = 1.0);
Params hard_regime();  // N=50, Γ=1.5, 1e-4 g, VDRC
}  // namespace scenario

}  // namespace microbed
