// The event loop of the vibrated column.
//
// ## Why the plate root search cannot miss a root
//
// The lowest free rod b flies freely above the "base": the plate, or the top of the resting stack that
// rides it (rods 0..b-1). The gap F(t) = z_b(t) - (d/2 + b d) - A0 sin(ωt) has F'' = -g + A0ω² sin(ωt),
// so F'' >= -M with M = g + A0ω². From any time t with F(t) >= 0,
//     F(t + s) >= F(t) + F'(t) s - M s²/2,
// and the right-hand side stays positive for s < s* = (F' + sqrt(F'² + 2 M F)) / M. No root of F lies in
// (t, t + s*): t + s* is a guaranteed lower bound of the next root (conservative advancement). The base
// slot of the scheduler holds such a bound; when it reaches the top of the queue it is refined (one
// "search step"), unless another event touched rod b first, which restarts the search from that event.
// The sequence of bounds increases monotonically to the first root and never passes it, grazing roots
// included: a grazing root is a root, and every bound is below it. We accept a root when F <= ftol
// (round-off scale) with F' < 0 (approaching). A point with F <= ftol and F' >= 0 is contact without
// approach: if F'' < 0 there (the base pushes) it is a landing at zero speed and the rod comes to rest;
// otherwise the gap opens.
//
// Two further lower bounds of the same root make the sequence short (docs/PERFORMANCE.md), and the step
// taken is the largest valid one:
//   - ceiling: the base never rises above c_b = d/2 + b d + A0. While z_b > c_b, F > 0 at least until the
//     rod's own parabola reaches c_b, a time known exactly and without trigonometry. A rod higher than
//     A0 above the ceiling is stepped with this bound alone (no sin/cos evaluated).
//   - final jump: with the plate to second order, F(t+s) = F + F's + F''s²/2 + R(s), |R(s)| <= A0ω³s³/6.
//     Let s_j be the first root of F + F's + F''s²/2 = c with c = ftol/2 (the model stays above c on
//     [0, s_j)). If A0ω³s_j³/6 <= c/2, then F >= c/2 > 0 on [t, t+s_j] and F(t+s_j) <= 3c/2 < ftol:
//     the next probe is the root itself, where the plain bound would need a few more steps.
//   - rising plate: while the plate rises (cos ωt > 0, the phase φ in (-π/2, π/2)), sin increases up to the
//     phase π/2, so F'' = -g + A0ω² sin does not decrease there and F(t+s) >= F + F's + F''s²/2 exactly, for
//     every s up to the time w of the phase π/2. A lower bound of w: θ/ω with θ = cos φ for φ in [0, π/2)
//     (π/2 - φ >= sin(π/2 - φ) = cos φ) and θ = π/2 - sin φ for φ in (-π/2, 0) (|φ| >= |sin φ|). So the
//     model's first root s_j at the level c (above), or θ/ω when it has none, capped at θ/ω, is a lower
//     bound of the next root with F >= c > 0 up to it: no remainder term, whatever the step's length.
//
// The take-off after resting contact is the one point where F = F' = F'' = 0 and s* = 0. There we know
// more: F'' > 0 while sin(ωt) > 1/Γ, so F > 0 until the phase π - asin(1/Γ); the search restarts there.
//
// ## Resting contact and the resting stack
//
// A landing whose rebound would come back within t_c (the rebound flight 2u'/|F''| < t_c, u' the
// outgoing relative speed) while the base pushes (F'' < 0) ends in resting contact: the rod rides the
// base, its remaining relative kinetic energy counted as dissipated. Rods in resting contact form the
// resting stack (rods 0..n_rest-1, touching, riding the plate rigidly). A rod landing on the stack top
// collides with it as with the plate (the stack is held by the plate, which has infinite mass); with the
// rule above it can join the stack. The stack leaves the plate when the plate's acceleration falls below
// -g (sin ωt = 1/Γ, rising): every contact force in it turns tensile at that instant, so the whole stack
// becomes free rods with equal velocities and zero gaps, which then move together exactly. This replaces
// the TC-elastic chatter (~1/t_c collisions per contact) of dense, weakly driven columns.
//
// ## Ties and stale events
//
// See scheduler.hpp: one prediction per slot, overwritten when a rod changes; ties go to the lower slot.
#include "microbed/engine.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace microbed {

namespace {
constexpr double kNever = Scheduler::kNever;
constexpr std::uint32_t kMaxSearchSteps = 100000;  // a search that long is a bug, not physics
std::string join_lines(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : "; ") + x;
  return s;
}
}  // namespace

Engine::Engine(const Params& p) {
  reconfigure(p);
#ifdef MICROBED_FAULT_INJECTION  // test builds only (engine_fault.cpp)
  fault_from_env();
#endif
}

void Engine::reconfigure(const Params& p) {
  const auto errs = p.validate_all();
  if (!errs.empty()) throw std::invalid_argument(join_lines(errs));
  const bool keep = !rods_.empty() && p.n == p_.n;
  std::vector<double> z, v;
  double tcyc = 0;
  if (keep) {
    state(z, v);
    tcyc = time_cycles();
  }
  p_ = p;
  g_ = p.g();
  a0_ = p.a0_m();
  omega_ = p.omega();
  period_ = 2 * kPi / omega_;
  aw_ = a0_ * omega_;
  aw2_ = a0_ * omega_ * omega_;
  m_bound_ = g_ + aw2_;
  k3_ = aw2_ * omega_ / 6;
  inv_omega_ = omega_ > 0 ? 1 / omega_ : 0;
  release_phase_ = p.gamma > 1 ? std::asin(1.0 / p.gamma) : kPi / 2;  // used only for Γ > 1
  landing_phase_ = kPi - release_phase_;
  vc_ = p.vc();
  tc_ = p.tc_s();
  v_rest_ = 1e-9 * std::sqrt(g_ * kD);
  contact_ = p.contact;
  lasting_span_ = static_cast<float>(p.lasting_span);
  inv_tc_ = tc_ > 0 ? 1 / tc_ : 0;
  lasting_count_ = p.lasting_count;
  lasting_rate_ = p.lasting_rate;
  lasting_off_rate_ = p.lasting_off_rate;
  lasting_on_ = false;
  low_windows_ = 0;
  rest_tc_ = p.resting == Resting::Tc;
  fast_trig_ = p.fast_math;
  law_ = RestitutionLaw(p);
  if (!keep) {
    reset(p.seed);
    return;
  }
  // Keep the rods (all free, at the positions and velocities they had) and the time in cycles.
  rng_.reseed(p.seed);
  const double t_rel_cycles = tcyc - std::floor(tcyc);
  epoch_ = static_cast<std::int64_t>(std::floor(tcyc));
  now_ = t_rel_cycles * period_;
  for (int i = 0; i < p_.n; ++i) set_free(i, now_, z[i], v[i]);
  clear_contacts();
  n_rest_ = 0;
  rest_since_ = now_;
  // A rod pushed below the new plate position is lifted onto it (reported as a reconfiguration, not a
  // collision; the energy reference restarts with the counters anyway).
  for (int i = 0; i < p_.n; ++i) {
    const double floor_z = plate_z_at(now_) + 0.5 * kD + i * kD;
    const double prev = i > 0 ? rods_[i - 1].z + kD : floor_z;
    rods_[i].z = std::max({rods_[i].z, floor_z, prev});
  }
  resize_scheduler();
  for (int k = 0; k + 1 < p_.n; ++k) schedule_pair(k);
  schedule_base_from(now_);
  sched_.set(kRelease, kNever);
  reset_counters();
  last_event_t_ = now_;
}

void Engine::resize_scheduler() {
  sched_.resize(kPair0 + std::max(0, p_.n - 1));
  // Pair slot 2 + k reads rods k-1 .. k+2 (the pair and the neighbours it re-predicts).
  sched_.set_prefetch(rods_.data(), sizeof(Rod), rods_.size(), -kPair0 - 1, -kPair0 + 2);
  update_lookahead();
  la_score_ = 0;
}

void Engine::reset(std::uint64_t seed) {
  rng_.reseed(seed);
  const int n = p_.n;
  rods_.assign(n, Rod{});
  e_join_.assign(n, 0.0);
  // A stacked column with small random gaps (up to 0.1 d each) and small random velocities
  // (up to ±0.1 A0ω, or ±0.1 sqrt(g d) for a still plate), at t = 0 with the plate at z0 = 0.
  const double vs = 0.1 * (aw_ > 0 ? aw_ : std::sqrt(g_ * kD));
  double z = 0.5 * kD;
  for (int i = 0; i < n; ++i) {
    z += 0.1 * kD * rng_.uniform();
    set_free(i, 0.0, z, vs * (2 * rng_.uniform() - 1));
    z += kD;
  }
  n_rest_ = 0;
  epoch_ = 0;
  now_ = 0;
  rest_since_ = 0;
  search_steps_since_hit_ = 0;
  resize_scheduler();
  for (int k = 0; k + 1 < n; ++k) schedule_pair(k);
  schedule_base_from(0.0);
  sched_.set(kRelease, kNever);
  reset_counters();
  last_event_t_ = 0;
}

void Engine::set_state(double t_cycles, const std::vector<double>& z, const std::vector<double>& v) {
  if (static_cast<int>(z.size()) != p_.n || static_cast<int>(v.size()) != p_.n)
    throw std::invalid_argument(fmt::format("set_state: need {} positions and velocities", p_.n));
  epoch_ = static_cast<std::int64_t>(std::floor(t_cycles));
  now_ = (t_cycles - static_cast<double>(epoch_)) * period_;
  for (int i = 0; i < p_.n; ++i) {
    if (!std::isfinite(z[i]) || !std::isfinite(v[i]))
      throw std::invalid_argument("set_state: non-finite state");
    const double floor_z = i == 0 ? plate_z_at(now_) + 0.5 * kD : z[i - 1] + kD;
    if (z[i] < floor_z - 1e-12)
      throw std::invalid_argument(
          fmt::format("set_state: rod {} at z = {} m overlaps (lowest allowed {} m)", i, z[i], floor_z));
    set_free(i, now_, z[i], v[i]);
  }
  clear_contacts();
  n_rest_ = 0;
  for (int k = 0; k + 1 < p_.n; ++k) schedule_pair(k);
  schedule_base_from(now_);
  sched_.set(kRelease, kNever);
  reset_counters();
  last_event_t_ = now_;
}

void Engine::reset_counters() {
  c_ = Counters{};
  win_t0_ = now_;
  win_c0_ = 0;
  rest_since_ = now_;
  e_start_ = energy();
  for (int k = 0; k < n_rest_; ++k) e_join_[k] = rod_energy(k, now_);
  worst_ledger_ = 0;
  instant_t_ = now_;
  instant_events_ = 0;
}

// ---- kinematics -------------------------------------------------------------------------------

// The plate's phase functions use one sincos everywhere (the search, the collisions, the resting stack and
// the validating mode see the same plate to the last bit): fastmath's, or libm's with --fast-math off.
inline fastmath::SinCos Engine::plate_sincos(double ph) const {
  if (fast_trig_) [[likely]]
    return fastmath::sincos(ph);
  return fastmath::SinCos{std::sin(ph), std::cos(ph)};
}
double Engine::plate_z_at(double t) const {
  return a0_ * plate_sincos(omega_ * t).s;
}
double Engine::plate_v_at(double t) const {
  return aw_ * plate_sincos(omega_ * t).c;
}

double Engine::zat(int i, double t) const {
  if (i < n_rest_) return plate_z_at(t) + 0.5 * kD + i * kD;
  const Rod& r = rods_[i];
  const double dt = t - r.t;
  return r.z + dt * (r.v - 0.5 * g_ * dt);
}

double Engine::vat(int i, double t) const {
  if (i < n_rest_) return plate_v_at(t);
  const Rod& r = rods_[i];
  return r.v - g_ * (t - r.t);
}

double Engine::rod_energy(int i, double t) const {
  const double v = vat(i, t);
  return 0.5 * v * v + g_ * (zat(i, t) - i * kD - 0.5 * kD);
}

double Engine::time_cycles() const {
  return static_cast<double>(epoch_) + now_ / period_;
}
double Engine::time_s() const {
  return static_cast<double>(epoch_) * period_ + now_;
}
double Engine::plate_z() const {
  return plate_z_at(now_);
}
double Engine::plate_v() const {
  return plate_v_at(now_);
}
double Engine::plate_phase() const {
  double ph = std::fmod(omega_ * now_, 2 * kPi);
  return ph < 0 ? ph + 2 * kPi : ph;
}

void Engine::state(std::vector<double>& z, std::vector<double>& v) const {
  z.resize(p_.n);
  v.resize(p_.n);
  for (int i = 0; i < p_.n; ++i) {
    z[i] = zat(i, now_);
    v[i] = vat(i, now_);
  }
}

double Engine::energy() const {
  double e = 0;
  for (int i = 0; i < p_.n; ++i) e += rod_energy(i, now_);
  return e;
}

double Engine::plate_work_net() const {
  double w = c_.w_plate_net;
  for (int k = 0; k < n_rest_; ++k) w += rod_energy(k, now_) - e_join_[k];
  return w;
}

double Engine::plate_work() const {
  double w = c_.w_plate_impulse;
  for (int k = 0; k < n_rest_; ++k) w += rod_energy(k, now_) - e_join_[k];
  return w;
}

double Engine::ledger_residual() const {
  return (energy() - e_start_) - (plate_work() - c_.d_pair - c_.d_plate);
}

double Engine::rest_time_rods() const {
  return c_.rest_time_rods + n_rest_ * (now_ - rest_since_);
}

double Engine::since_last_collision_s(int i) const {
  return now_ - rods_[i].t_last;
}

bool Engine::bonded_above(int i) const {
  return rods_[i].bond != 0;
}

// ---- prediction -------------------------------------------------------------------------------

double Engine::pair_time(int k) const {
  if (k < n_rest_ || rods_[k].bond)
    return kNever;  // inside the stack, or the stack top (the base event handles it)
  return pair_time_free(k, now_);
}

void Engine::schedule_pair(int k) {
  if (k < 0 || k + 1 >= p_.n) return;
  sched_.set(kPair0 + k, pair_time(k));
}

void Engine::schedule_base_from(double t_from) {
  search_steps_since_hit_ = 0;
  if (n_rest_ >= p_.n) {
    sched_.set(kBase, kNever);
    return;
  }
  // Probe at once (this saves a queue round trip per restart): either something is due at t_from,
  // or the first conservative-advancement bound is already known.
  BaseProbe pr;
  sched_.set(kBase, base_probe(t_from, &pr) ? t_from : pr.next);
}

double Engine::safe_step(double F, double dF) const {
  // The largest s with F + F's - M s²/2 > 0 for M = g + A0ω² >= max(-F''): (F' + sqrt(F'² + 2MF)) / M,
  // in the form without cancellation for F' < 0, (2F) / (sqrt(F'² + 2MF) - F'). One division, its
  // operands selected without a branch (the sign of F' is a coin toss). A window-dependent tighter M
  // (a second sqrt and division) was tried: fewer steps, but slower, as each step waits for both.
  F = std::max(F, 0.0);
  const double root = std::sqrt(dF * dF + 2 * m_bound_ * F);
  const bool up = dF >= 0;
  const double num = up ? dF + root : 2 * F;
  const double den = up ? m_bound_ : root - dF;
  return num / den;
}

bool Engine::base_probe(double t, BaseProbe* pr) const {
  const int b = n_rest_;
  const double zb = zfree(b, t), vb = vfree(b, t);  // rod b is the lowest free rod
  // Height above the ceiling c_b (the highest point the base ever reaches).
  const double H = ceiling_height(b, zb);
  if (H > a0_ && H > 1e-6 * kD) {
    // Far above: F >= H > 0 until the rod itself descends to c_b (exact, no trigonometry). (The second
    // test is for a still plate, A0 = 0: the last approach goes through the root test below.)
    pr->zb = zb;
    pr->vb = vb;
    pr->F = H;
    pr->dF = vb;
    pr->next = t + ceiling_step(H, vb);
    return false;
  }
  const double ph = omega_ * t;
  const auto sc = plate_sincos(ph);
  const double sphi = sc.s, cphi = sc.c;
  pr->zb = zb;
  pr->vb = vb;
  pr->sphi = sphi;
  pr->cphi = cphi;
  pr->F = zb - (0.5 * kD + b * kD) - a0_ * sphi;
  pr->V = aw_ * cphi;
  pr->dF = pr->vb - pr->V;
  pr->ddF = -g_ + aw2_ * sphi;
  return base_decide(t, H, pr);
}

// The part of the probe after the evaluation: is a collision due, else the next lower bound. Also used
// right after a collision with the base, whose evaluation (same time, same position, same phase) only
// needs the new velocity: bit for bit what a fresh probe would compute, without a second sincos.
bool Engine::base_decide(double t, double H, BaseProbe* pr) const {
  const double zb = pr->zb, vb = pr->vb, F = pr->F, dF = pr->dF, ddF = pr->ddF;
  const double ftol = 1e-13 + 1e-15 * std::fabs(zb);
  if (!(F > ftol || (dF >= 0 && !(ddF < 0 && dF < v_rest_)))) return true;  // a collision is due
  if (F <= ftol && ddF > 0 && p_.gamma > 1) {
    // Gap opening from contact (take-off): F stays > 0 while sin(ωt) > 1/Γ.
    const double turn = next_phase_time_from(t, landing_phase_);
    if (turn > t) {
      pr->next = turn;
      return false;
    }
  }
  double s = safe_step(F, dF);
  if (H > 0) s = std::max(s, ceiling_step(H, vb));
  if (F > ftol) {
    // Final jump (top of the file): the first root of the quadratic model at the level c = ftol/2.
    const double c = 0.5 * ftol, fc = F - c;
    const double disc = dF * dF - 2 * ddF * fc;
    const double den = std::sqrt(std::max(disc, 0.0)) - dF;
    const bool has_root = disc >= 0 && den > 0;
    const double sj = has_root ? 2 * fc / den : kNever;
    if (has_root && k3_ * sj * sj * sj <= 0.5 * c) {
      s = std::max(s, sj);
    } else if (pr->V > 0) {
      // Rising plate (top of the file): the model is a lower bound of F up to the phase π/2.
      const double w = (pr->sphi >= 0 ? pr->cphi : 0.5 * kPi - pr->sphi) * inv_omega_;
      s = std::max(s, std::min(sj, w));
    }
  }
  pr->next = t + s;
  return false;
}

// The time for a free rod at height H > 0 above the ceiling, moving at v, to descend to it (the first
// positive root of H + v s - g s²/2), in the form without cancellation.
double Engine::ceiling_step(double H, double v) const {
  const double root = std::sqrt(v * v + 2 * g_ * H);
  return v > 0 ? (v + root) / g_ : 2 * H / (root - v);
}

double Engine::next_phase_time(double phase) const {
  return next_phase_time_from(now_, phase);
}

double Engine::next_phase_time_from(double t0, double phase) const {
  // First t >= t0 with ωt ≡ phase (mod 2π).
  const double two_pi = 2 * kPi;
  const double k = std::ceil((omega_ * t0 - phase) / two_pi);
  double t = (phase + two_pi * k) / omega_;
  if (t < t0) t += period_;
  return t;
}

void Engine::schedule_release() {
  if (n_rest_ == 0 || p_.gamma <= 1.0 || a0_ <= 0) {
    sched_.set(kRelease, kNever);
    return;
  }
  sched_.set(kRelease, next_phase_time(release_phase_));
}

// The TC guard's test for rod i at time t (a collision within t_c of the rod's previous one is flagged).
//  elastic: the pure rule: every flagged collision is elastic.
//  lasting: pure TC (flagged collisions elastic) while the column collides at a rate pure TC gets through
//           (lasting_window). Above that rate, a rod's contact is lasting when its chain of collisions, each
//           within t_c of its previous one, spans lasting_span · t_c or holds lasting_count collisions (a
//           rattling cluster, a rod chattering on its base); a flagged collision then merges the bodies or
//           rests the body on a pushing base.
//  merge:   every flagged collision is a lasting contact, except that at one instant an impact propagating
//           through touching rods is not: a rod's first two collisions at that instant (hit from one side,
//           passing the impulse on) are ordinary, a third and later ones are elastic (the TC rule: a finite
//           number of elastic collisions ends the cascade, where inelastic ones could collapse in zero time).
Engine::Guard Engine::guard(int i, double t) const {
  const Rod& r = rods_[i];
  if (!(t - r.t_last < tc_)) return Guard::None;
  switch (contact_) {
    case Contact::Elastic:
      return Guard::Instant;
    case Contact::Lasting:
      if (!lasting_on_) return Guard::Instant;
      return r.span + static_cast<float>((t - r.t_last) * inv_tc_) >= lasting_span_ ||
                     r.chain + 1 >= lasting_count_
                 ? Guard::Lasting
                 : Guard::Instant;
    case Contact::Merge:
      if (t == r.t_last) return r.same < 2 ? Guard::None : Guard::Instant;
      return Guard::Lasting;
  }
  return Guard::Instant;
}

inline void Engine::touch(int i, double t) {
  Rod& r = rods_[i];
  const double dt = t - r.t_last;
  const bool flagged = dt < tc_;
  r.span = flagged ? r.span + static_cast<float>(dt * inv_tc_) : 0.0f;
  r.chain = flagged ? static_cast<std::uint8_t>(r.chain + (r.chain < 255)) : 0;
  if (t == r.t_last) {
    if (r.same < 255) ++r.same;
  } else {
    r.t_last = t;
    r.same = 1;
  }
}

void Engine::lasting_window(double t) {
  const double span = t - win_t0_;
  const double count = static_cast<double>(c_.collisions - win_c0_);
  // A window shorter than a cycle closes early when it already holds more than lasting_rate collisions per
  // rod: the rate over the cycle from its start is above the threshold whatever follows, and a column that
  // needs the treatment is not made to pay a whole cycle of pure TC first (docs/MODEL.md).
  if (!(span >= period_) && (lasting_on_ || !(count > lasting_rate_ * p_.n))) return;
  const double rate = span >= period_ ? count * period_ / (span * p_.n) : count / p_.n;
  if (lasting_on_) c_.lasting_time_s += span;
  // Off again only when no rod rests on the base and the rate has stayed low for kLastingOffWindows windows
  // in a row: a resting stack is itself a lasting contact, and a column that rests or flies between bursts
  // would otherwise meet each burst in pure TC (docs/MODEL.md).
  low_windows_ = rate > lasting_off_rate_ || n_rest_ > 0 ? 0 : low_windows_ + 1;
  const bool on = lasting_on_ ? low_windows_ < kLastingOffWindows : rate > lasting_rate_;
  c_.lasting_on += on && !lasting_on_;
  c_.lasting_off += !on && lasting_on_;
  lasting_on_ = on;
  win_t0_ = t;
  win_c0_ = c_.collisions;
}

inline double Engine::restitution(double v_rel, double t, int a, int b, bool& tc, bool& lasting) {
  // Fast path: neither rod collided within t_c (the guard's tests below all start with this one).
  if (!(t - rods_[a].t_last < tc_) && !(b >= 0 && t - rods_[b].t_last < tc_)) [[likely]] {
    tc = lasting = false;
    return law_(v_rel, rng_);
  }
  if (contact_ == Contact::Lasting) lasting_window(t);
  const Guard ga = guard(a, t), gb = b >= 0 ? guard(b, t) : Guard::None;
  const Guard gm = ga > gb ? ga : gb;
  tc = gm != Guard::None;
  lasting = gm == Guard::Lasting;
  return tc ? 1.0 : law_(v_rel, rng_);
}

// ---- events -----------------------------------------------------------------------------------

EventKind Engine::do_base(double t) {
  const int b = n_rest_;
  BaseProbe pr;
  // Refine the lower bound step by step while it stays the earliest event (ties go to the base slot, as
  // in the queue): each step is exactly the queue's search event, without the round trip. The loop
  // stops before the epoch would need a rebase, so the arithmetic is the same as one step per event.
  const double t_other = std::min({sched_.rest_min(), kRebaseCycles * period_, horizon_});
  while (!base_probe(t, &pr)) {
    if (++search_steps_since_hit_ > kMaxSearchSteps)
      throw ValidationError(fmt::format(
          "plate root search did not converge after {} steps at t = {} cycles (rod {}, F = {:.3e} m, "
          "F' = {:.3e} m/s)",
          kMaxSearchSteps, time_cycles(), b, pr.F, pr.dF));
    ++c_.search_steps;
    if (!(pr.next <= t_other) || p_.validate) {
      sched_.set(kBase, pr.next);
      return EventKind::Search;
    }
    t = pr.next;
    now_ = last_event_t_ = t;
    ++c_.events;
  }
  const double zb = pr.zb, vb = pr.vb, dF = pr.dF, ddF = pr.ddF;
  const double V = pr.V;  // the base's velocity
  // A collision with the base (plate for b == 0, the resting stack's top otherwise).
  const double u = std::max(-dF, 0.0);  // approach speed
  bool tc = false, lasting = false;
  const double r = restitution(u, t, b, b - 1, tc, lasting);
  const double u_out = r * u;
  // Resting contact: the base pushes (F'' < 0) and either the rebound is below the round-off floor, or it
  // would return within t_c (resting rule tc), or the guard flags a lasting contact.
  const bool rest = ddF < 0 && (u_out < v_rest_ || (rest_tc_ && 2 * u_out < -ddF * tc_) || lasting);
  const EventKind kind = b == 0 ? EventKind::Plate : EventKind::Stack;
  ++c_.collisions;
  ++(b == 0 ? c_.plate : c_.stack);
  if (tc) ++c_.tc_elastic;
  touch(b, t);
  if (b > 0) touch(b - 1, t);
  const int top = cluster_top(b);  // the lowest free body: rods b..top (a cluster when top > b)
  if (rest) {
    ++c_.resting;
    // The whole body comes to rest on the base. Energy of each rod before (its actual position) and
    // after (snapped onto the base, moving with it) goes into the plate's net work.
    double e_before = 0, w_impulse = 0;
    for (int q = b; q <= top; ++q) {
      e_before += rod_energy(q, t);
      w_impulse += (V - vat(q, t)) * V - g_ * zat(q, t);  // J·V; the gap it closes (below)
    }
    c_.rest_time_rods += n_rest_ * (t - rest_since_);
    rest_since_ = t;
    for (int q = b; q < top; ++q) rods_[q].bond = 0;
    n_rest_ = top + 1;
    double e_after = 0;
    for (int q = b; q <= top; ++q) {
      e_join_[q] = rod_energy(q, t);
      e_after += e_join_[q];
      w_impulse += g_ * zat(q, t);  // snapped onto the base: the round-off gap F <= ftol it closed
      touch(q, t);
    }
    c_.w_plate_net += e_after - e_before;
    c_.w_plate_impulse += w_impulse;
    c_.d_plate += 0.5 * (top - b + 1) * u * u;
    c_.d_rest += 0.5 * (top - b + 1) * u * u;
    // Pairs inside the body were bonded (never); (top, top+1) is now the base event of rod top+1.
    if (top + 1 < p_.n) sched_.set(kPair0 + top, kNever);
    if (b == 0) schedule_release();
    schedule_base_from(t);
  } else if (lasting) {
    // A lasting contact that cannot rest (the base pulls away faster than g): the body rebounds as a
    // whole, elastically (the TC rule), so the contact does not chatter in zero time.
    const double v_new = V + u_out;
    const double m = top - b + 1;
    c_.w_plate_net += 0.5 * m * (v_new * v_new - vb * vb);
    c_.w_plate_impulse += m * (v_new - vb) * V;
    c_.d_plate += 0.5 * m * (u * u - u_out * u_out);
    for (int q = b; q <= top; ++q) set_free(q, t, zat(q, t), v_new);
    schedule_pair(top);
    schedule_base_from(t);
  } else {
    // The body breaks up: rod b rebounds, the rods above keep their velocity and the impulse travels up
    // by ordinary collisions at zero gap.
    const double v_new = V + u_out;
    c_.w_plate_net += 0.5 * (v_new * v_new - vb * vb);
    c_.w_plate_impulse += (v_new - vb) * V;
    const double d = 0.5 * (u * u - u_out * u_out);
    c_.d_plate += d;
    if (b > 0) c_.d_stack += d;
    if (top > b) dissolve(b, top, t);
    set_free(b, t, zb, v_new);
    // Only (b, b+1) changes: the other rods of the former body keep equal velocities (never), and
    // (top, top+1) keeps its prediction.
    schedule_pair(b);
    // The search restarts here: the probe at t with the new velocity (base_decide).
    search_steps_since_hit_ = 0;
    pr.vb = v_new;
    pr.dF = v_new - pr.V;
    sched_.set(kBase, base_decide(t, ceiling_height(b, zb), &pr) ? t : pr.next);
  }
  if (obs_) obs_->on_collision(Collision{kind, b, time_cycles(), u, rest ? 0.0 : r, tc, rest, V, vb});
  return kind;
}

int Engine::cluster_bottom(int i) const {
  while (i > n_rest_ && rods_[i - 1].bond) --i;
  return i;
}
int Engine::cluster_top(int i) const {
  while (i + 1 < p_.n && rods_[i].bond) ++i;
  return i;
}

void Engine::dissolve(int lo, int hi, double t) {
  for (int q = lo; q <= hi; ++q) {
    if (q < hi) rods_[q].bond = 0;
    set_free(q, t, zat(q, t), vat(q, t));
  }
}

void Engine::do_pair(int k, double t) {
  const int i = k, j = k + 1;
  // Lookahead (long columns, see lookahead_): every path below re-keys this pair, so drop it now and find
  // the next event, the runner-up unless this event's new keys come earlier; its rods are then fetched
  // while this event is computed, and the two events' cache misses overlap. Whether it pays is measured
  // as the run goes: it is wasted where the next event is usually a neighbour's new key (a cascade in a
  // dense cluster, when the scheduler's cached minimum answers without a search).
  const bool ahead = lookahead_ && la_score_ >= kLookaheadOn;
  int predicted = -1;
  if (ahead) {
    sched_.set(kPair0 + k, kNever);
    predicted = sched_.warm();
    ++c_.lookahead;
  }
  // A pair event implies both rods free (pairs in or at the top of the resting stack are never keyed).
  const double vi = vfree(i, t), vj = vfree(j, t);
  const double delta = vi - vj;
  if (!(delta > 0)) {  // round-off made it non-approaching: re-predict
    schedule_pair(k);
    return;
  }
  bool tc = false, lasting = false;
  double r = restitution(delta, t, i, j, tc, lasting);
  // Lasting contact (contact model `merge`): a collision within t_c of an earlier one merges the two
  // bodies into one rigid cluster (completely inelastic, momentum conserved). Any other collision breaks
  // the bodies up (if they are clusters) and is an ordinary binary collision of rods i and j; the impulse
  // then travels through the former clusters by collisions at zero gap.
  if (lasting) {
    ++c_.sticky;
    const int lo = cluster_bottom(i), hi = cluster_top(j);
    const double ma = i - lo + 1, mb = hi - j + 1;
    const double vm = (ma * vi + mb * vj) / (ma + mb);
    for (int q = lo; q <= hi; ++q) set_free(q, t, zat(q, t), vm);  // exactly equal velocities
    for (int q = lo; q < hi; ++q) rods_[q].bond = 1;
    const double d = 0.5 * (ma * mb / (ma + mb)) * delta * delta;
    c_.d_pair += d;
    c_.d_merge += d;
    r = 0;
    // One body lo..hi with a new velocity: only its outer pairs change; (i, j) is now bonded.
    sched_.set(kPair0 + k, kNever);
    if (lo == n_rest_)
      schedule_base_from(t);
    else
      schedule_pair(lo - 1);
    schedule_pair(hi);
  } else {
    if ((i > n_rest_ && rods_[i - 1].bond) || rods_[j].bond) dissolve(cluster_bottom(i), cluster_top(j), t);
    const double h = 0.5 * (1 + r) * delta;
    const double zi = zfree(i, t), zj = zfree(j, t), vi2 = vi - h, vj2 = vj + h;
    set_free(i, t, zi, vi2);
    set_free(j, t, zj, vj2);
    c_.d_pair += 0.25 * (1 - r * r) * delta * delta;
    // Only rods i and j changed velocity; the pair itself now separates (Δ' = -rΔ), or moves together
    // for r = 0. The other rods of former clusters keep equal velocities (their pairs: never). Rods
    // i-1 (if free) and j+1 are free and no longer bonded to i, j (dissolved above).
    if (i == n_rest_)
      schedule_base_from(t);
    else
      sched_.set(kPair0 + i - 1, contact_time(t, zfree(i - 1, t), vfree(i - 1, t), zi, vi2));
    sched_.set(kPair0 + k, kNever);
    if (j + 1 < p_.n) sched_.set(kPair0 + j, contact_time(t, zj, vj2, zfree(j + 1, t), vfree(j + 1, t)));
  }
  if (lookahead_) {
    // Useful when the next event is found by a search: with lookahead, the one it made; without, the
    // one the next read will make.
    const bool useful = ahead ? !sched_.stale() && sched_.cached_rest_slot() == predicted : sched_.stale();
    la_score_ = useful ? std::min(la_score_ + 1, kLookaheadMax) : std::max(la_score_ - 1, 0);
  }
  ++c_.collisions;
  ++c_.pair;
  if (tc) ++c_.tc_elastic;
  touch(i, t);
  touch(j, t);
  if (obs_) obs_->on_collision(Collision{EventKind::Pair, i, time_cycles(), delta, r, tc, lasting, vi, vj});
}

void Engine::do_release(double t) {
  const int nr = n_rest_;
  const double V = plate_v_at(t);
  const double zp = plate_z_at(t);
  for (int k = 0; k < nr; ++k) {
    const double z = zp + 0.5 * kD + k * kD;
    // The contact force's work on a rod that rode the plate: its energy change while resting.
    const double w = 0.5 * V * V + g_ * (z - k * kD - 0.5 * kD) - e_join_[k];
    c_.w_plate_net += w;
    c_.w_plate_impulse += w;
    set_free(k, t, z, V);
  }
  c_.rest_time_rods += nr * (t - rest_since_);
  rest_since_ = t;
  n_rest_ = 0;
  ++c_.releases;
  sched_.set(kRelease, kNever);
  for (int k = 0; k < nr; ++k) schedule_pair(k);
  // Rod 0 leaves with F = F' = F'' = 0: no root before the phase π - asin(1/Γ) (see the top of the file).
  schedule_base_from(next_phase_time(landing_phase_));
}

EventKind Engine::step() {
  const auto [slot, t] = sched_.top_event();
  if (t == kNever) return EventKind::None;
  if (p_.validate && t < last_event_t_ - 1e-12 * std::max(1.0, std::fabs(t)))
    throw ValidationError(
        fmt::format("event order violated: t = {:.17g} s after {:.17g} s (slot {})", t, last_event_t_, slot));
  if (p_.validate) check_progress(t);
  last_event_t_ = t;
  now_ = t;
  ++c_.events;
  EventKind kind;
#ifdef MICROBED_FAULT_INJECTION  // test builds only (engine_fault.cpp)
  if (fault_.kind != Fault::None && fault_skip_event(slot, t)) {
    kind = EventKind::Search;
  } else
#endif
      if (slot == kBase) {
    kind = do_base(t);
  } else if (slot == kRelease) {
    do_release(t);
    kind = EventKind::Release;
  } else {
    do_pair(slot - kPair0, t);
    kind = EventKind::Pair;
  }
  if (now_ > kRebaseCycles * period_) rebase();
#ifdef MICROBED_FAULT_INJECTION  // test builds only (engine_fault.cpp)
  if (fault_.kind != Fault::None) fault_after_event();
#endif
  if (p_.validate) validate_after(now_);
  return kind;
}

void Engine::advance_to_cycles(double t_cycles) {
  for (;;) {
    double target = (t_cycles - static_cast<double>(epoch_)) * period_;
    if (sched_.top_time() > target) {
      // Nothing happens before the target. A long jump (a column at rest, Γ < 1) moves the epoch by
      // whole cycles first, so the clock never holds a huge time (phase precision at 1e8 cycles).
      const double whole = std::floor(t_cycles) - static_cast<double>(epoch_);
      if (whole > 2.0 * kRebaseCycles) {
        shift_epoch(static_cast<std::int64_t>(whole) - kRebaseCycles);
        target = (t_cycles - static_cast<double>(epoch_)) * period_;
      }
      if (target > now_) now_ = target;
      break;
    }
    horizon_ = target;
    try {
      step();
    } catch (...) {
      horizon_ = kNever;
      throw;
    }
    horizon_ = kNever;
  }
  if (now_ > kRebaseCycles * period_) rebase();
}

void Engine::advance_collisions(std::uint64_t count) {
  const std::uint64_t target = c_.collisions + count;
  while (c_.collisions < target)
    if (step() == EventKind::None) break;
}

void Engine::rebase() {
  const auto blocks = static_cast<std::int64_t>(std::floor(now_ / (kRebaseCycles * period_)));
  if (blocks > 0) shift_epoch(blocks * kRebaseCycles);
}

void Engine::shift_epoch(std::int64_t cycles) {
  const double shift = static_cast<double>(cycles) * period_;
  for (auto& r : rods_) r.t -= shift;
  for (auto& r : rods_) r.t_last -= shift;
  rest_since_ -= shift;
  win_t0_ -= shift;
  now_ -= shift;
  last_event_t_ -= shift;
  instant_t_ -= shift;
  sched_.shift(shift);
  epoch_ += cycles;
}

// ---- validating mode --------------------------------------------------------------------------

void Engine::check_invariants() const {
  validate_after(now_);
}

void Engine::check_progress(double t) const {
  // One instant: within a few ulps of the clock (a cascade through touching rods is many events at exactly
  // one time, each rod a bounded number of them under the TC rule; a Zeno loop is unbounded).
  const double tol = 8 * std::numeric_limits<double>::epsilon() * std::max(std::fabs(t), period_);
  if (!(t <= instant_t_ + tol)) {
    instant_t_ = t;
    instant_events_ = 0;
    return;
  }
  const std::uint64_t bound =
      kMaxEventsAtInstant + kMaxEventsAtInstantPerRod * static_cast<std::uint64_t>(p_.n);
  if (++instant_events_ > bound)
    throw ValidationError(fmt::format(
        "no progress: {} events at t = {:.17g} cycles without the clock advancing (a Zeno loop; the bound is "
        "{} + {} per rod)",
        instant_events_, time_cycles(), kMaxEventsAtInstant, kMaxEventsAtInstantPerRod));
}

void Engine::validate_after(double t) const {
  const int n = p_.n;
  double zprev = 0;
  for (int i = 0; i < n; ++i) {
    const double z = zat(i, t), v = vat(i, t);
    if (!std::isfinite(z) || !std::isfinite(v))
      throw ValidationError(
          fmt::format("non-finite state: rod {} z = {} v = {} at t = {} cycles", i, z, v, time_cycles()));
    const double tol = 1e-10 + 1e-12 * std::fabs(z);
    if (i == 0) {
      const double F = z - 0.5 * kD - plate_z_at(t);
      if (F < -tol)
        throw ValidationError(
            fmt::format("rod 0 below the plate by {:.3e} m at t = {} cycles", -F, time_cycles()));
    } else {
      const double gap = z - zprev - kD;
      if (gap < -tol)
        throw ValidationError(fmt::format("overlap of rods {} and {} by {:.3e} m at t = {} cycles", i - 1, i,
                                          -gap, time_cycles()));
    }
    zprev = z;
  }
  // Energy ledger: E(now) - E(start) = W_plate,net - D_rod-rod.
  const double e = energy();
  const double w = plate_work_net();
  const double err = (e - e_start_) - (w - c_.d_pair);
  const double scale =
      std::fabs(e) + std::fabs(e_start_) + std::fabs(w) + c_.d_pair + c_.d_plate + n * g_ * kD * 1e-6;
  const double rel = std::fabs(err) / scale;
  // The same from the impulses: E(now) - E(start) = Σ J·V - D_pair - D_plate (every dissipation path).
  const double w_imp = plate_work();
  const double err_imp = (e - e_start_) - (w_imp - c_.d_pair - c_.d_plate);
  const double rel_imp = std::fabs(err_imp) / (scale + std::fabs(w_imp));
  worst_ledger_ = std::max({worst_ledger_, rel, rel_imp});
  if (!(rel < 1e-9))
    throw ValidationError(fmt::format("energy ledger off by {:.3e} J/kg (relative {:.3e}) at t = {} cycles",
                                      err, rel, time_cycles()));
  if (!(rel_imp < 1e-9))
    throw ValidationError(
        fmt::format("impulse ledger off by {:.3e} J/kg (relative {:.3e}) at t = {} cycles: E(now) - E(start) "
                    "differs from "
                    "the plate's work from impulses - D_pair - D_plate",
                    err_imp, rel_imp, time_cycles()));
}

// ---- scenarios --------------------------------------------------------------------------------

namespace scenario {
Params paper_default() {
  return Params{};
}
Params single_rod(Law law, double r, double gamma, double g_scale) {
  Params p;
  p.n = 1;
  p.law = law;
  p.r_c = r;
  p.gamma = gamma;
  p.g_scale = g_scale;
  p.warmup = 100;
  p.cycles = 100;
  return p;
}
Params hard_regime() {
  Params p;
  p.n = 50;
  p.gamma = 1.5;
  p.g_scale = 1e-4;
  p.cycles = 200;
  p.warmup = 300;
  return p;
}
}  // namespace scenario

}  // namespace microbed
