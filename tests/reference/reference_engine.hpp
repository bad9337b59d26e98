#pragma once
// A reference engine for the tests, written from docs/PHYSICS.md alone (not from src/): plain structs, no
// scheduler (the next event is found by scanning every candidate: each neighbour pair and the plate), long
// double arithmetic with libm only, its own plate-root search (interval subdivision with the bound
// |F''| <= g + A0 ω², then bisection), its own TC rule, its own restitution laws and its own measurement
// of λ, Z̄, ⟨z_cm⟩, ⟨E⟩ and P_diss (docs/PHYSICS.md §5, §6). It has no resting contact, no clusters and
// no contact model: where the production engine takes those paths the differential tests do not compare.
//
// It takes a microbed::Params only as the list of the user's choices (N, law, ε, r_c, Γ, g_scale, A0, t_c
// rule, seed, P(r)); every derived quantity (g, ω, v_c, t_c) is computed here from PHYSICS.md's formulas.
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "microbed/params.hpp"

namespace microbed::reference {

using Real = long double;
inline constexpr Real kInf = std::numeric_limits<Real>::infinity();

enum class Kind { None, Pair, Plate };

// The model's constants, derived from the user's choices by docs/PHYSICS.md §1, §2, §4.
struct Model {
  int n = 1;
  Law law = Law::Crc;
  Real d = 0.01L;                 // rod length, m
  Real g0 = 9.8L;                 // m/s²
  Real r_c = 0.92L, eps = 0.92L;  // CRC's r; ε of the velocity-dependent laws
  Real vc = 0, g = 0, a0 = 0;     // m/s, m/s², m
  Real gamma = 0, omega = 0;      // Γ, rad/s
  Real tc = 0;                    // s (0: no guard)
  std::vector<Real> edges, dens;  // P(r) of law random: bin edges and densities
  static Model from(const Params& p);
  Real period() const;
  // r(v) of docs/PHYSICS.md §2's table, v the relative normal speed (not for law random).
  Real restitution(Real v) const;
  // Plate position and velocity at phase ωt.
  Real plate_z(Real phase) const;
  Real plate_v(Real phase) const;
  // |F''| of the gap between rod 0 and the plate never exceeds this: g + A0 ω².
  Real curvature_bound() const { return g + a0 * omega * omega; }
};

struct Rod {
  Real z = 0, v = 0;    // at the column's time t
  Real t_last = -kInf;  // time of its last collision (s, same clock as t)
};

// One candidate event: its kind, the lower rod (pair) or 0 (plate), its time (s).
struct Candidate {
  Kind kind = Kind::None;
  int i = -1;
  Real t = kInf;
};

// One collision as the reference computed it.
struct Event {
  Kind kind = Kind::None;
  int i = -1;               // lower rod (pair), 0 (plate)
  Real t = 0;               // s
  Real v_rel = 0;           // relative normal speed at impact (|u| or Δ), m/s
  Real r = 1;               // restitution applied
  bool tc = false;          // the TC rule made it elastic
  Real tc_margin = 0;       // min over the rods of |t − t_last − t_c| (s): how close the TC decision was
  Real dissipated = 0;      // J/kg
  Real v_lo = 0, v_hi = 0;  // velocities after: rod i and i + 1 (pair); the plate's and rod 0's (plate)
};

class Engine {
 public:
  explicit Engine(const Model& m, std::uint64_t seed = 1);
  const Model& model() const { return m_; }

  // Set the whole state: time t (s), plate phase ωt at that time (rad), every rod's z, v and the time
  // since its last collision (s; +inf before the first).
  void set_state(Real t, Real phase, const std::vector<double>& z, const std::vector<double>& v,
                 const std::vector<double>& since);
  // The stacked column of docs/PHYSICS.md §5 with small random gaps and velocities, at t = 0.
  void reset(std::uint64_t seed);

  // Every candidate event from the current state: each approaching neighbour pair, and the first root of
  // the plate gap at or before `horizon` (s after now; +inf: search until one is found). Sorted by time.
  std::vector<Candidate> candidates(Real horizon = kInf) const;
  Candidate next(Real horizon = kInf) const;
  // Move every rod to c.t by free flight and apply the collision (r_override: law random's r as drawn
  // elsewhere, used unless the TC rule makes it elastic).
  Event collide(const Candidate& c, const Real* r_override = nullptr);
  Event step();             // next() and collide() (law random draws its own r)
  void advance_to(Real t);  // every event up to t, then free flight to t
  void fly_to(Real t);      // free flight of every rod to t (no event may be due before t)

  Real time() const { return t_; }
  Real phase() const;  // ωt mod 2π
  const std::vector<Rod>& rods() const { return rods_; }
  Real energy() const;  // Σ v²/2 + g z_i*
  // First root of the plate gap F(s) = z_0(now + s) − z_plate(now + s) − d/2 in [0, horizon] (s after
  // now), +inf if none. Exposed for its own test.
  Real plate_root(Real horizon) const;

  std::uint64_t collisions = 0, tc_elastic = 0;
  Real dissipated = 0;
  std::function<void(const Event&)> on_event;

 private:
  Real draw_r();
  Model m_;
  std::mt19937_64 rng_;
  Real t_ = 0, t0_ = 0, phase0_ = 0;
  std::vector<Rod> rods_;
};

// The observables of docs/PHYSICS.md §6 from samples of a trajectory and its collisions.
class Measurement {
 public:
  explicit Measurement(const Model& m) : m_(m) {}
  // A sample at time t (s) of every rod's z, v.
  void sample(Real t, const std::vector<Real>& z, const std::vector<Real>& v);
  // A collision: its kind, relative speed and the r applied; its dissipation is computed here.
  void collision(Kind k, Real v_rel, Real r);
  std::uint64_t samples() const { return n_; }
  Real lambda() const;  // ⟨z_N* − z_1*⟩ / (A0 Γ)
  Real zbar() const;    // ⟨(1/N) Σ z_i*⟩ / (A0 Γ)
  Real zcm_d() const;   // ⟨(1/N) Σ z_i⟩ / d (the raw centre of mass)
  Real energy() const;  // ⟨E⟩
  // Dissipation between the first and the last sample / their time apart.
  Real power_diss() const;
  Real tau_d_f() const;  // ⟨E⟩ f / P_diss

 private:
  Model m_;
  std::uint64_t n_ = 0;
  Real s_dil_ = 0, s_cm_ = 0, s_raw_ = 0, s_e_ = 0;
  Real d_ = 0, d_at_last_ = 0, t_first_ = 0, t_last_ = 0;
};

// One run of the protocol (docs/PHYSICS.md §5) by the reference engine: warm-up to warmup·N collisions,
// on to the next whole cycle, `cycles` cycles sampled samples_per_cycle times a cycle.
struct RunResult {
  Real lambda = 0, zbar = 0, zcm_d = 0, energy = 0, power_diss = 0, tau_d_f = 0;
  std::uint64_t collisions = 0, tc_elastic = 0;
};
RunResult run_protocol(const Params& p);

}  // namespace microbed::reference
