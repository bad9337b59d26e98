// The reference engine (reference_engine.hpp): docs/PHYSICS.md in long double, by brute force.
#include "reference_engine.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <stdexcept>

namespace microbed::reference {

namespace {
constexpr Real kPiL = 3.141592653589793238462643383279502884L;
// π/2 in two parts (hi has 32 significant bits, so q · hi is exact for the small q used here).
constexpr Real kHalfPiHi = 1.5707963267341256141662597656250L;
constexpr Real kHalfPiLo = 6.0771005065061922267354178198e-11L;

// sin and cos of x by libm on [−π/4, π/4] after reducing x by a whole number q of π/2 (glibc reduces any
// larger long double argument by its slow multi-precision path). |x| stays below a few 2π here (the phase is
// kept in [0, 2π) and the search looks at most a period ahead at a time), where the two-part π/2 leaves an
// error below 1e-19 rad.
void sincos_reduced(Real x, Real& s, Real& c) {
  const Real q = std::floor(x / (kPiL / 2) + 0.5L);
  const Real y = (x - q * kHalfPiHi) - q * kHalfPiLo;
  const Real sy = std::sin(y), cy = std::cos(y);
  switch (static_cast<long long>(q) & 3) {
    case 0:
      s = sy, c = cy;
      break;
    case 1:
      s = cy, c = -sy;
      break;
    case 2:
      s = -sy, c = -cy;
      break;
    default:
      s = -cy, c = sy;
      break;
  }
}
Real sin_reduced(Real x) {
  Real s, c;
  sincos_reduced(x, s, c);
  return s;
}
Real cos_reduced(Real x) {
  Real s, c;
  sincos_reduced(x, s, c);
  return c;
}
}  // namespace

Model Model::from(const Params& p) {
  Model m;
  m.n = p.n;
  m.law = p.law;
  m.r_c = p.r_c;
  m.eps = p.eps;
  // §2: v_c = sqrt(g0 d) unless given; a material constant, independent of g.
  m.vc = p.v_c > 0 ? static_cast<Real>(p.v_c) : std::sqrt(m.g0 * m.d);
  // §1: g = g_scale g0, A0 in units of d, Γ = A0 ω² / g.
  m.g = static_cast<Real>(p.g_scale) * m.g0;
  m.a0 = static_cast<Real>(p.a0) * m.d;
  m.gamma = p.gamma;
  // A0 = 0 is a still plate; Γ then only sets the cycle length, as if A0 were d (docs/MODEL.md).
  m.omega = std::sqrt(m.gamma * m.g / (m.a0 > 0 ? m.a0 : m.d));
  // §4: t_c = 1e-5 s sqrt(1e-4 g0 / g) (scaled), or fixed, or off.
  switch (p.tc_rule) {
    case TcRule::Scaled:
      m.tc = 1e-5L * std::sqrt(1e-4L * m.g0 / m.g);
      break;
    case TcRule::Fixed:
      m.tc = p.tc;
      break;
    case TcRule::Off:
      m.tc = 0;
      break;
  }
  for (double e : p.r_pdf_edges) m.edges.push_back(e);
  for (double x : p.r_pdf_density) m.dens.push_back(x);
  return m;
}

Real Model::period() const {
  return 2 * kPiL / omega;
}

Real Model::restitution(Real v) const {
  const Real x = v / vc;
  switch (law) {
    case Law::Crc:
      return r_c;
    case Law::Vdrc:
      return x < 1 ? 1 - (1 - eps) * std::pow(x, 0.2L) : eps;
    case Law::Bizon:
      return x < 1 ? 1 - (1 - eps) * std::pow(x, 0.75L) : eps;
    case Law::McNamaraFalcon:
      return x < 1 ? 1 - (1 - eps) * std::pow(x, 0.2L) : eps * std::pow(x, -0.25L);
    case Law::Random:
    case Law::Table:  // a measured law: the production engine's PCHIP is checked against its rows instead
      break;
  }
  throw std::logic_error("reference: laws random and table have no closed-form r(v) here");
}

Real Model::plate_z(Real phase) const {
  return a0 * sin_reduced(phase);
}
Real Model::plate_v(Real phase) const {
  return a0 * omega * cos_reduced(phase);
}

Engine::Engine(const Model& m, std::uint64_t seed) : m_(m), rng_(seed), rods_(m.n) {}

void Engine::set_state(Real t, Real phase, const std::vector<double>& z, const std::vector<double>& v,
                       const std::vector<double>& since) {
  t_ = t;
  t0_ = t;
  phase0_ = phase;
  for (int i = 0; i < m_.n; ++i) {
    rods_[i].z = z[i];
    rods_[i].v = v[i];
    rods_[i].t_last = std::isinf(since[i]) ? -kInf : t - static_cast<Real>(since[i]);
  }
}

void Engine::reset(std::uint64_t seed) {
  rng_.seed(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  t_ = t0_ = phase0_ = 0;
  // Stacked on the plate (at z = 0 for phase 0) with gaps up to d/10 and velocities up to ±0.1 A0ω.
  Real z = m_.d / 2;
  for (int i = 0; i < m_.n; ++i) {
    z += m_.d * 0.1L * static_cast<Real>(u(rng_));
    rods_[i].z = z;
    rods_[i].v = 0.1L * m_.a0 * m_.omega * (2 * static_cast<Real>(u(rng_)) - 1);
    rods_[i].t_last = -kInf;
    z += m_.d;
  }
  collisions = tc_elastic = 0;
  dissipated = 0;
}

Real Engine::energy() const {
  Real e = 0;
  for (int i = 0; i < m_.n; ++i) {
    const Real zs = rods_[i].z - i * m_.d - m_.d / 2;
    e += rods_[i].v * rods_[i].v / 2 + m_.g * zs;
  }
  return e;
}

namespace {
// The gap of rod 0 above the plate, s after now, and its derivative.
struct Gap {
  Real z, v, g, a0, w, ph, half_d;
  Real f(Real s) const { return z + v * s - g * s * s / 2 - a0 * sin_reduced(ph + w * s) - half_d; }
  Real df(Real s) const { return v - g * s - a0 * w * cos_reduced(ph + w * s); }
};

struct Search {
  const Gap& gap;
  Real m;      // |F''| <= m
  Real h_min;  // intervals shorter than this are not split further
  // No root in [a, b] (F(a) > 0, F(b) > 0) by one of three lower bounds of a function with |F''| <= m:
  // the chord minus m h²/8; the tangent at a minus m s²/2; the tangent at b minus m s²/2.
  bool excluded(Real fa, Real dfa, Real fb, Real dfb, Real h) const {
    if (std::min(fa, fb) - m * h * h / 8 > 0) return true;
    if (std::min(fa, fa + dfa * h - m * h * h / 2) > 0) return true;
    if (std::min(fb, fb - dfb * h - m * h * h / 2) > 0) return true;
    return false;
  }
  // F' < 0 on all of [a, b]: F' <= min(F'(a) + m (x − a), F'(b) + m (b − x)) <= (F'(a) + F'(b) + m h)/2.
  bool decreasing(Real dfa, Real dfb, Real h) const { return (dfa + dfb + m * h) / 2 < 0; }
  Real bisect(Real a, Real b) const {
    for (int k = 0; k < 200 && b - a > LDBL_EPSILON * std::max(std::fabs(b), Real(1e-30)); ++k) {
      const Real mid = (a + b) / 2;
      if (mid <= a || mid >= b) break;
      (gap.f(mid) <= 0 ? b : a) = mid;
    }
    return b;
  }
  // The first s in (a, b] with F(s) <= 0, given F(a) > 0; +inf if none.
  Real first(Real a, Real fa, Real dfa, Real b, Real fb, Real dfb, int depth) const {
    const Real h = b - a;
    if (fb > 0 && excluded(fa, dfa, fb, dfb, h)) return kInf;
    if (fb <= 0 && decreasing(dfa, dfb, h)) return bisect(a, b);
    if (h < h_min || depth > 200) return fb <= 0 ? bisect(a, b) : kInf;
    const Real mid = a + h / 2;
    const Real fm = gap.f(mid), dfm = gap.df(mid);
    if (fm <= 0) return first(a, fa, dfa, mid, fm, dfm, depth + 1);
    const Real left = first(a, fa, dfa, mid, fm, dfm, depth + 1);
    if (left < kInf) return left;
    return first(mid, fm, dfm, b, fb, dfb, depth + 1);
  }
};
}  // namespace

Real Engine::plate_root(Real horizon) const {
  const Rod& r = rods_[0];
  const Gap gap{r.z, r.v, m_.g, m_.a0, m_.omega, phase(), m_.d / 2};
  const Real period = m_.period();
  const Search s{gap, m_.curvature_bound(), period * 1e-12L};
  Real a = 0, fa = gap.f(0), dfa = gap.df(0);
  if (fa <= 0) {
    // In contact now (a collision just happened, or round-off put the rod a hair below): approaching is a
    // collision now; leaving, the rod is clear of the plate from s1 = F'(0)/m on, where
    // F >= F(0) + F'(0)² / (2m) > 0 (F(0) is at most round-off below 0).
    if (dfa < 0) return 0;
    if (dfa == 0) return 0;
    a = dfa / s.m;
    fa = gap.f(a);
    dfa = gap.df(a);
    for (int k = 0; fa <= 0 && k < 60; ++k) {
      a *= 2;
      fa = gap.f(a);
      dfa = gap.df(a);
    }
    if (fa <= 0) return 0;
  }
  // Search chunk by chunk (a period each), up to the horizon.
  while (a < horizon) {
    const Real b = std::min(a + period, horizon);
    const Real fb = gap.f(b), dfb = gap.df(b);
    const Real root = s.first(a, fa, dfa, b, fb, dfb, 0);
    if (root < kInf) return root;
    if (!std::isfinite(horizon) && a > 1e7L * period) break;  // never comes down: cannot happen with g > 0
    a = b;
    fa = fb;
    dfa = dfb;
  }
  return kInf;
}

std::vector<Candidate> Engine::candidates(Real horizon) const {
  std::vector<Candidate> out;
  Real first_pair = kInf;
  for (int k = 0; k + 1 < m_.n; ++k) {
    // Both rods fall alike, so their distance changes linearly: gap(s) = gap − Δ s.
    // Approaching, by more than the round-off of two velocities given as doubles (rods that move together,
    // e.g. released together from a rest, differ by that much when evaluated at one time).
    const Real dv = rods_[k].v - rods_[k + 1].v;
    if (dv <= 4 * DBL_EPSILON * (std::fabs(rods_[k].v) + std::fabs(rods_[k + 1].v))) continue;
    const Real gap = rods_[k + 1].z - rods_[k].z - m_.d;
    const Real s = gap > 0 ? gap / dv : 0;
    out.push_back({Kind::Pair, k, t_ + s});
    first_pair = std::min(first_pair, s);
  }
  // The plate only matters up to the first pair event (with a margin for near-ties) and the horizon.
  const Real h = std::min(horizon, first_pair < kInf ? first_pair * (1 + 1e-6L) + 1e-15L : kInf);
  const Real s = plate_root(h);
  if (s < kInf) out.push_back({Kind::Plate, 0, t_ + s});
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.t < b.t; });
  return out;
}

Candidate Engine::next(Real horizon) const {
  const auto c = candidates(horizon);
  return c.empty() ? Candidate{} : c.front();
}

Real Engine::phase() const {
  return std::fmod(phase0_ + m_.omega * (t_ - t0_), 2 * kPiL);
}

void Engine::fly_to(Real t) {
  const Real s = t - t_;
  for (auto& r : rods_) {
    r.z += r.v * s - m_.g * s * s / 2;
    r.v -= m_.g * s;
  }
  t_ = t;
  // Keep the phase's origin near now (the plate's sin and cos then see small arguments, and ω (t − t0)
  // keeps its precision over long runs).
  if (t_ - t0_ > 64 * m_.period()) {
    phase0_ = phase();
    t0_ = t_;
  }
}

Real Engine::draw_r() {
  // Inverse CDF of the piecewise-constant P(r).
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Real total = 0;
  for (size_t b = 0; b < m_.dens.size(); ++b) total += m_.dens[b] * (m_.edges[b + 1] - m_.edges[b]);
  Real x = static_cast<Real>(u(rng_)) * total;
  for (size_t b = 0; b < m_.dens.size(); ++b) {
    const Real w = m_.dens[b] * (m_.edges[b + 1] - m_.edges[b]);
    if (x <= w && w > 0) return m_.edges[b] + (m_.edges[b + 1] - m_.edges[b]) * x / w;
    x -= w;
  }
  return m_.edges.back();
}

Event Engine::collide(const Candidate& c, const Real* r_override) {
  fly_to(c.t);
  Event e;
  e.kind = c.kind;
  e.i = c.i;
  e.t = c.t;
  // §4: elastic when t − t_last < t_c for either rod (the plate: the rod's own).
  auto tc_test = [&](int k) {
    const Real since = t_ - rods_[k].t_last;
    e.tc_margin = std::min(e.tc_margin, std::fabs(since - m_.tc));
    return m_.tc > 0 && since < m_.tc;
  };
  e.tc_margin = kInf;
  auto pick_r = [&](Real v) {
    if (e.tc) return Real(1);
    if (r_override) return *r_override;
    return m_.law == Law::Random ? draw_r() : m_.restitution(v);
  };
  if (c.kind == Kind::Pair) {
    Rod& lo = rods_[c.i];
    Rod& hi = rods_[c.i + 1];
    const bool a = tc_test(c.i), b = tc_test(c.i + 1);
    e.tc = a || b;
    // §3: Δ = v_i − v_j > 0; v_i' = v_i − (1+r)/2 Δ, v_j' = v_j + (1+r)/2 Δ; D = (1 − r²) Δ²/4.
    const Real delta = lo.v - hi.v;
    e.v_rel = std::fabs(delta);
    e.r = pick_r(e.v_rel);
    lo.v -= (1 + e.r) / 2 * delta;
    hi.v += (1 + e.r) / 2 * delta;
    e.dissipated = (1 - e.r * e.r) * delta * delta / 4;
    e.v_lo = lo.v;
    e.v_hi = hi.v;
    lo.t_last = hi.t_last = t_;
  } else {
    Rod& r0 = rods_[0];
    e.tc = tc_test(0);
    // §3: u = v_1 − V < 0; v_1' = V − r(|u|) u; D = (1 − r²) u²/2.
    const Real V = m_.plate_v(phase());
    const Real u = r0.v - V;
    e.v_rel = std::fabs(u);
    e.r = pick_r(e.v_rel);
    r0.v = V - e.r * u;
    e.dissipated = (1 - e.r * e.r) * u * u / 2;
    e.v_lo = V;
    e.v_hi = r0.v;
    r0.t_last = t_;
  }
  ++collisions;
  if (e.tc) ++tc_elastic;
  dissipated += e.dissipated;
  if (on_event) on_event(e);
  return e;
}

Event Engine::step() {
  const Candidate c = next();
  if (c.kind == Kind::None) return {};
  return collide(c);
}

void Engine::advance_to(Real t) {
  for (;;) {
    const Candidate c = next(t - t_);
    if (c.kind == Kind::None || c.t > t) break;
    collide(c);
  }
  fly_to(t);
}

void Measurement::sample(Real t, const std::vector<Real>& z, const std::vector<Real>& v) {
  const int n = m_.n;
  auto zs = [&](int i) { return z[i] - i * m_.d - m_.d / 2; };
  Real cm = 0, raw = 0, e = 0;
  for (int i = 0; i < n; ++i) {
    cm += zs(i);
    raw += z[i];
    e += v[i] * v[i] / 2 + m_.g * zs(i);
  }
  s_dil_ += zs(n - 1) - zs(0);
  s_cm_ += cm / n;
  s_raw_ += raw / n;
  s_e_ += e;
  if (n_ == 0) {
    t_first_ = t;
    d_ = 0;
  }
  t_last_ = t;
  d_at_last_ = d_;
  ++n_;
}

void Measurement::collision(Kind k, Real v_rel, Real r) {
  if (n_ == 0) return;  // before the first sample: not part of the measured interval
  d_ += (1 - r * r) * v_rel * v_rel / (k == Kind::Pair ? 4 : 2);
}

namespace {
Real a0_gamma(const Model& m) {
  const Real aw = m.a0 * m.omega;
  return aw * aw / m.g;  // §6: A0 Γ = (A0 ω)² / g
}
}  // namespace

Real Measurement::lambda() const {
  return s_dil_ / n_ / a0_gamma(m_);
}
Real Measurement::zbar() const {
  return s_cm_ / n_ / a0_gamma(m_);
}
Real Measurement::zcm_d() const {
  return s_raw_ / n_ / m_.d;
}
Real Measurement::energy() const {
  return s_e_ / n_;
}
Real Measurement::power_diss() const {
  return d_at_last_ / (t_last_ - t_first_);
}
Real Measurement::tau_d_f() const {
  return energy() / power_diss() / m_.period();
}

RunResult run_protocol(const Params& p) {
  const Model m = Model::from(p);
  Engine e(m, p.seed);
  e.reset(p.seed);
  const auto target = static_cast<std::uint64_t>(p.warmup * m.n);
  while (e.collisions < target) e.step();
  const Real period = m.period();
  const Real t0 = std::ceil(e.time() / period) * period;
  e.advance_to(t0);
  Measurement meas(m);
  e.on_event = [&](const Event& ev) { meas.collision(ev.kind, ev.v_rel, ev.r); };
  const std::uint64_t c0 = e.collisions, tc0 = e.tc_elastic;
  const auto n_samples = static_cast<std::uint64_t>(p.cycles * p.samples_per_cycle);
  std::vector<Real> z(m.n), v(m.n);
  for (std::uint64_t k = 0; k <= n_samples; ++k) {
    e.advance_to(t0 + period * static_cast<Real>(k) / p.samples_per_cycle);
    for (int i = 0; i < m.n; ++i) {
      z[i] = e.rods()[i].z;
      v[i] = e.rods()[i].v;
    }
    meas.sample(e.time(), z, v);
  }
  RunResult r;
  r.lambda = meas.lambda();
  r.zbar = meas.zbar();
  r.zcm_d = meas.zcm_d();
  r.energy = meas.energy();
  r.power_diss = meas.power_diss();
  r.tau_d_f = meas.tau_d_f();
  r.collisions = e.collisions - c0;
  r.tc_elastic = e.tc_elastic - tc0;
  return r;
}

}  // namespace microbed::reference
