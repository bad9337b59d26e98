// The engine against the reference engine (tests/reference/): an independent implementation of
// docs/PHYSICS.md in long double with its own event search, TC rule, laws and measurement.
//
// Event by event: columns are chaotic, so before every event the reference is set to the engine's state
// (time, plate phase, every rod's z, v and time since its last collision); it predicts the next event from
// there, the engine steps, and the two must agree on the kind, the rods, the time, the TC flag, the
// velocities after and the dissipation. Events on paths the reference does not have (a resting body, rods
// bonded into a cluster, contact model lasting engaged, a landing that comes to rest) are counted and not
// compared.
#include <doctest/doctest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core_helpers.hpp"
#include "microbed/measure.hpp"
#include "microbed/run.hpp"
#include "reference_engine.hpp"
#include "reference_points.hpp"

using namespace microbed;
namespace ref = microbed::reference;

namespace {

struct Tap : CollisionObserver {
  std::vector<Collision> seen;
  void on_collision(const Collision& c) override { seen.push_back(c); }
};

double ulp(double x) {
  return std::nextafter(std::fabs(x), INFINITY) - std::fabs(x);
}

struct Tally {
  long compared = 0, tc = 0, tc_borderline = 0, skip_rest = 0, skip_bond = 0, skip_lasting = 0,
       skip_multi = 0, skip_roundoff = 0, mismatches = 0, above_vc = 0;
  double worst_t = 0, worst_v = 0, worst_d = 0;  // worst |difference| / tolerance
};

ref::Kind kind_of(EventKind k) {
  return k == EventKind::Pair ? ref::Kind::Pair : k == EventKind::Plate ? ref::Kind::Plate : ref::Kind::None;
}

// The engine's state as the reference takes it.
void sync(const Engine& e, ref::Engine& r, std::vector<double>& z, std::vector<double>& v,
          std::vector<double>& since) {
  e.state(z, v);
  since.resize(e.n());
  for (int i = 0; i < e.n(); ++i) since[i] = e.since_last_collision_s(i);
  r.set_state(e.time_s(), e.plate_phase(), z, v, since);
}

// Compare `events` consecutive events of the engine (after its warm-up) with the reference.
Tally compare_events(const Params& p, long events, long warmup_collisions) {
  Engine e(p);
  e.reset(p.seed);
  e.advance_collisions(static_cast<std::uint64_t>(warmup_collisions));
  Tap tap;
  e.set_observer(&tap);
  const ref::Model m = ref::Model::from(p);
  ref::Engine r(m);
  std::vector<double> z, v, since, z2, v2;
  Tally t;
  const double acc = static_cast<double>(m.curvature_bound());  // bounds |d(v − V)/dt|
  const double v_roundoff = 1e-14 * (p.a0_m() * p.omega() + std::sqrt(p.g() * kD));
  long processed = 0;
  while (t.compared < events && processed < 50 * events) {
    bool skip_bond = false;
    for (int i = 0; i + 1 < e.n(); ++i) skip_bond = skip_bond || e.bonded_above(i);
    const bool skip_rest = e.n_resting() > 0, skip_lasting = e.lasting_engaged();
    const double t_before = e.time_s();
    const double d_before = e.counters().d_pair + e.counters().d_plate;
    if (!skip_bond && !skip_rest && !skip_lasting) sync(e, r, z, v, since);
    tap.seen.clear();
    EventKind k;
    do k = e.step();
    while (k == EventKind::Search);
    ++processed;
    if (skip_rest || skip_bond || skip_lasting) {
      (skip_rest ? t.skip_rest : skip_bond ? t.skip_bond : t.skip_lasting) += 1;
      continue;
    }
    if (tap.seen.size() != 1) {
      ++t.skip_multi;
      continue;
    }
    const Collision& c = tap.seen.front();
    if (c.rested) {
      ++t.skip_rest;
      continue;
    }
    // The reference's candidates from the synced state; the engine's event must be among them, first up to
    // the time tolerance.
    const auto cands = r.candidates();
    const double dt_prod = e.time_s() - t_before;
    e.state(z2, v2);
    const int i_hi = c.kind == EventKind::Pair ? c.i + 1 : 0;
    const double zscale = std::fabs(z2[c.i]) + std::fabs(z2[i_hi]) + p.a0_m();
    // Time: 1e-9 of the time to the event, plus the round-off floor of the synced state itself: the engine's
    // positions are doubles (a few ulp), which moves a root by ulp(z)/(closing speed), and its clock is a
    // double (ulp(t)); 8 of each.
    // A plate root is accepted by the engine at a gap F <= 1e-13 m + 1e-15 |z| (docs/MODEL.md, "Events"),
    // which moves it earlier by up to that over the closing speed.
    const double accept = c.kind == EventKind::Plate ? (1e-13 + 1e-15 * std::fabs(z2[0])) : 0.0;
    const double floor_t = (8 * ulp(zscale) + accept) / std::max(c.v_rel, 1e-300) + 8 * ulp(e.time_s());
    const double tol_t = 1e-9 * std::fabs(dt_prod) + floor_t;
    const ref::Candidate* hit = nullptr;
    for (const auto& cand : cands)
      if (cand.kind == kind_of(c.kind) && cand.i == c.i) hit = &cand;
    // The reference searches the plate only up to its first pair event (and a margin); an engine plate event
    // that is later by less than the tolerance is looked for up to the engine's time and the tolerance.
    ref::Candidate plate;
    if (!hit && c.kind == EventKind::Plate) {
      const ref::Real s = r.plate_root(dt_prod + 2 * tol_t);
      if (s < ref::kInf) {
        plate = {ref::Kind::Plate, 0, r.time() + s};
        hit = &plate;
      }
    }
    bool ok = hit != nullptr && !cands.empty();
    double dt_ref = 0;
    if (ok) {
      dt_ref = static_cast<double>(hit->t - r.time());
      ok = std::fabs(dt_ref - dt_prod) <= tol_t && static_cast<double>(hit->t - cands.front().t) <= 2 * tol_t;
      t.worst_t = std::max(t.worst_t, std::fabs(dt_ref - dt_prod) / tol_t);
    }
    // A pair that approaches at no more than the round-off of its velocities (rods moving together, e.g.
    // released together from a rest): the reference does not count that as approaching
    // (reference_engine.cpp); the engine may touch them at that speed. Not compared, counted. Round-off of a
    // velocity evaluated as v − g (t − t_ref) is ~1e-16 of the column's speed scale A0ω + sqrt(g d); 100
    // times that is the line.
    if (c.kind == EventKind::Pair && c.v_rel <= v_roundoff) {
      ++t.skip_roundoff;
      continue;
    }
    if (!ok) {
      ++t.mismatches;
      if (t.mismatches <= 5) {
        std::printf(
            "  mismatch at event %ld: engine kind %d rod %d dt %.17g v_rel %.3g (v %.3g); reference first %d "
            "rod %d dt %.17g\n",
            processed, static_cast<int>(c.kind), c.i, dt_prod, c.v_rel, std::fabs(c.v_above),
            cands.empty() ? -1 : static_cast<int>(cands.front().kind), cands.empty() ? -1 : cands.front().i,
            cands.empty() ? 0.0 : static_cast<double>(cands.front().t - r.time()));
      }
      continue;
    }
    const ref::Real r_drawn = c.r;
    const ref::Event ev = r.collide(*hit, p.law == Law::Random ? &r_drawn : nullptr);
    // The TC decision: the same, unless the rod's time since its last collision is within the time
    // tolerance of t_c (then either answer is right at this precision).
    const double tol_tc = tol_t + 8 * ulp(static_cast<double>(m.tc));
    if (ev.tc != c.tc_elastic) {
      if (static_cast<double>(ev.tc_margin) <= tol_tc) {
        ++t.tc_borderline;
        continue;
      }
      ++t.mismatches;
      if (t.mismatches <= 5)
        std::printf("  TC mismatch at event %ld: engine %d reference %d (margin %.3g s, t_c %.3g s)\n",
                    processed, c.tc_elastic, ev.tc, static_cast<double>(ev.tc_margin),
                    static_cast<double>(m.tc));
      continue;
    }
    if (c.tc_elastic) ++t.tc;
    // Velocities after: 1e-9 of the speeds involved, 8 ulp, and what the time difference |δt| does to them
    // (rods fall by g δt, the plate's velocity moves by up to A0 ω² δt; the rule multiplies by <= 2).
    const double dt_err = std::fabs(dt_ref - dt_prod);
    const double vs = std::fabs(v2[c.i]) + std::fabs(v2[i_hi]) + c.v_rel;
    const double tol_v = 1e-9 * vs + 8 * ulp(vs) + 2 * acc * dt_err;
    const double dv = c.kind == EventKind::Pair
                          ? std::max(std::fabs(v2[c.i] - static_cast<double>(ev.v_lo)),
                                     std::fabs(v2[c.i + 1] - static_cast<double>(ev.v_hi)))
                          : std::fabs(v2[0] - static_cast<double>(ev.v_hi));
    // Dissipation: 1e-9 of the collision's kinetic energy scale v_rel², 8 ulp of the engine's cumulative
    // counters (the delta of a running sum), and the δt effect on v_rel (δ(v²) <= 2 v δv).
    const double d_after = e.counters().d_pair + e.counters().d_plate;
    const double dd = std::fabs((d_after - d_before) - static_cast<double>(ev.dissipated));
    const double tol_d = 1e-9 * c.v_rel * c.v_rel + 8 * ulp(d_after) + 2 * c.v_rel * 2 * acc * dt_err;
    t.worst_v = std::max(t.worst_v, dv / tol_v);
    t.worst_d = std::max(t.worst_d, dd / tol_d);
    if (dv > tol_v || dd > tol_d) {
      ++t.mismatches;
      if (t.mismatches <= 5)
        std::printf(
            "  outcome mismatch at event %ld (kind %d, tc %d): |dv| %.3g (tol %.3g), |dD| %.3g (tol %.3g)\n",
            processed, static_cast<int>(c.kind), c.tc_elastic, dv, tol_v, dd, tol_d);
      continue;
    }
    ++t.compared;
    if (c.v_rel >= static_cast<double>(m.vc)) ++t.above_vc;
  }
  return t;
}

struct Case {
  Law law;
  bool fast_math;
  int n;
  double g_scale, gamma;
};

std::string describe(const Case& c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s fast-math %s N=%d g=%g Gamma=%g", std::string(law_name(c.law)).c_str(),
                c.fast_math ? "on" : "off", c.n, c.g_scale, c.gamma);
  return buf;
}

Params params_of(const Case& c) {
  Params p;
  p.law = c.law;
  p.fast_math = c.fast_math;
  p.n = c.n;
  p.g_scale = c.g_scale;
  p.gamma = c.gamma;
  p.seed = 7;
  if (c.law == Law::Random) testing::uniform_r_pdf(p, 0.8, 1.0);
  return p;
}

}  // namespace

TEST_CASE("reference engine: the plate root by subdivision and bisection, against a flight in closed form") {
  // A rod thrown up from the plate's top at v from a plate at rest (Γ → 0 is not allowed: use a tiny A0 ω
  // by a large A0 and small Γ is not needed): the root of z + v s − g s²/2 − A0 sin(φ + ω s) − d/2 = 0 for
  // A0 = d, Γ = 1.5 checked by evaluating the gap there (|F| at the root is round-off) and by the sign
  // just before it (no earlier root in a fine scan).
  Params p;
  p.n = 1;
  p.law = Law::Crc;
  p.gamma = 1.5;
  p.g_scale = 1;
  const ref::Model m = ref::Model::from(p);
  ref::Engine r(m);
  for (double v0 : {0.05, 0.3, 1.0}) {
    CAPTURE(v0);
    const double z0 = 0.5 * kD + m.a0 * std::sin(0.3) + 1e-4;  // 0.1 mm above the plate at phase 0.3
    r.set_state(0, 0.3, {z0}, {v0}, {INFINITY});
    const ref::Real s = r.plate_root(ref::kInf);
    REQUIRE(std::isfinite(static_cast<double>(s)));
    auto gap = [&](ref::Real x) {
      return z0 + v0 * x - m.g * x * x / 2 - m.a0 * std::sin(0.3L + m.omega * x) - m.d / 2;
    };
    // At the root the gap is round-off of its terms (long double, terms of order 1e-2 m: 1e-19 m; 1e-15 m is
    // far above that and far below any gap a wrong root would leave).
    CHECK(std::fabs(static_cast<double>(gap(s))) < 1e-15);
    // No earlier root: the gap is positive on a scan of 1e5 points before it.
    bool positive = true;
    for (int k = 1; k < 100000; ++k) positive = positive && gap(s * k / 100000) > 0;
    CHECK(positive);
  }
}

TEST_CASE("reference engine: event by event against the engine, every law, fast math on and off") {
  // Every value of every factor: law (5), fast math (on, off), N (1, 2, 10, 30), g (1, 1e-4), Γ (1.5, 10);
  // 10^4 compared events each.
  const Case cases[] = {
      {Law::Crc, true, 10, 1, 10},
      {Law::Crc, false, 1, 1e-4, 1.5},
      {Law::Vdrc, true, 30, 1e-4, 10},
      {Law::Vdrc, false, 2, 1, 1.5},
      {Law::Bizon, true, 2, 1e-4, 10},
      {Law::Bizon, false, 30, 1, 1.5},
      {Law::McNamaraFalcon, true, 1, 1, 10},
      {Law::McNamaraFalcon, false, 10, 1e-4, 1.5},
      {Law::Random, true, 10, 1, 1.5},
      {Law::Random, false, 30, 1e-4, 10},
      // Most collisions at g and Γ = 10 are above v_c: each velocity-dependent law's branch there, both
      // kernels.
      {Law::Vdrc, true, 10, 1, 10},
      {Law::Vdrc, false, 2, 1, 10},
      {Law::Bizon, true, 10, 1, 10},
      {Law::Bizon, false, 2, 1, 10},
      {Law::McNamaraFalcon, false, 10, 1, 10},
  };
  long total = 0, total_tc = 0;
  std::map<std::pair<int, bool>, long> above_vc;  // (law, fast math) -> compared events with v_rel >= v_c
  for (const Case& c : cases) {
    CAPTURE(describe(c));
    const Params p = params_of(c);
    // 10^4 compared events after a warm-up of 2000 collisions per rod (out of the initial stack).
    const Tally t = compare_events(p, 10000, 2000L * c.n);
    std::printf(
        "reference engine, %s: %ld compared (%ld TC-flagged, %ld TC borderline), skipped: %ld rest, "
        "%ld bonded, %ld lasting, %ld multi, %ld round-off approach; %ld mismatches; worst |diff|/tol: "
        "time %.2g, v %.2g, D %.2g\n",
        describe(c).c_str(), t.compared, t.tc, t.tc_borderline, t.skip_rest, t.skip_bond, t.skip_lasting,
        t.skip_multi, t.skip_roundoff, t.mismatches, t.worst_t, t.worst_v, t.worst_d);
    CHECK(t.mismatches == 0);
    CHECK(t.compared >= 10000);
    total += t.compared;
    total_tc += t.tc;
    above_vc[{static_cast<int>(c.law), c.fast_math}] += t.above_vc;
  }
  // Each velocity-dependent law above v_c, fast math on and off: at least 1000 compared collisions there.
  for (Law law : {Law::Vdrc, Law::Bizon, Law::McNamaraFalcon}) {
    for (bool fm : {true, false}) {
      CAPTURE(std::string(law_name(law)));
      CAPTURE(fm);
      const long n_above = above_vc[{static_cast<int>(law), fm}];
      std::printf("reference engine, %s fast-math %s: %ld compared collisions at v_rel >= v_c\n",
                  std::string(law_name(law)).c_str(), fm ? "on" : "off", n_above);
      CHECK(n_above >= 1000);
    }
  }
  std::printf("reference engine: %ld events compared, %ld of them TC-flagged\n", total, total_tc);
  CHECK(total_tc > 0);
}

TEST_CASE(
    "reference engine: run freely from one state, the two engines agree over the first tens of events") {
  // From one state (TC memories cleared on both sides) each engine runs on its own. Chaos amplifies the
  // round-off difference (double against long double) by a factor per collision, so they agree only for a
  // while: every event until then must be the same kind on the same rods, at the same time (1e-9 of the time
  // since the start) with the same velocities of every rod (1e-9 of the largest speed).
  struct Free {
    Law law;
    int n;
    double g_scale, gamma;
    int min_agree;  // events that must agree (tens; measured: printed below)
  };
  const Free cases[] = {
      {Law::Vdrc, 10, 1e-4, 10, 50}, {Law::Crc, 10, 1, 10, 50}, {Law::Bizon, 2, 1, 1.5, 10}};
  for (const Free& f : cases) {
    CAPTURE(std::string(law_name(f.law)));
    CAPTURE(f.n);
    Params p;
    p.law = f.law;
    p.n = f.n;
    p.g_scale = f.g_scale;
    p.gamma = f.gamma;
    p.seed = 3;
    Engine warm(p);
    warm.reset(p.seed);
    warm.advance_collisions(2000ull * f.n);
    std::vector<double> z, v;
    warm.state(z, v);
    Engine e(p);
    e.set_state(warm.time_cycles(), z, v);
    Tap tap;
    e.set_observer(&tap);
    ref::Engine r(ref::Model::from(p));
    const std::vector<double> never(f.n, INFINITY);
    const double t_start = e.time_s();
    r.set_state(t_start, e.plate_phase(), z, v, never);
    int agree = 0;
    for (int k = 0; k < 2000; ++k) {
      tap.seen.clear();
      EventKind kind;
      do kind = e.step();
      while (kind == EventKind::Search);
      if (tap.seen.size() != 1 || tap.seen[0].rested) break;
      const ref::Event ev = r.step();
      const Collision& c = tap.seen[0];
      e.state(z, v);
      double vmax = 0, dv = 0;
      for (int i = 0; i < f.n; ++i) {
        vmax = std::max(vmax, std::fabs(v[i]));
        dv = std::max(dv, std::fabs(v[i] - static_cast<double>(r.rods()[i].v)));
      }
      const double dt = std::fabs(e.time_s() - static_cast<double>(ev.t));
      if (kind_of(c.kind) != ev.kind || c.i != ev.i || dt > 1e-9 * (e.time_s() - t_start) || dv > 1e-9 * vmax)
        break;
      ++agree;
    }
    std::printf("reference engine, free run %s N=%d g=%g Gamma=%g: %d events agree\n",
                std::string(law_name(f.law)).c_str(), f.n, f.g_scale, f.gamma, agree);
    CHECK(agree >= f.min_agree);
  }
}

TEST_CASE(
    "reference engine: its measurement of one trajectory equals the engine's Measurement to round-off") {
  // The engine's trajectory, sampled on the protocol's grid (10 a cycle) and observed collision by collision,
  // measured twice: by microbed::Measurement and by the reference's Measurement (its own z*, A0 Γ, E and
  // dissipation (1 − r²) v²/4 or /2 from each collision's v_rel and r). A fluidised column, so no collision
  // takes the contact model's paths (checked).
  for (Law law : {Law::Vdrc, Law::Crc, Law::Bizon}) {
    CAPTURE(std::string(law_name(law)));
    Params p;
    p.law = law;
    p.n = 10;
    p.g_scale = 1;
    p.gamma = 10;
    Engine e(p);
    e.reset(4);
    e.advance_collisions(20000);
    e.advance_to_cycles(std::ceil(e.time_cycles()));
    Measurement m(p);
    const ref::Model model = ref::Model::from(p);
    ref::Measurement rm(model);
    struct Both : CollisionObserver {
      Measurement* m;
      ref::Measurement* rm;
      void on_collision(const Collision& c) override {
        m->on_collision(c);
        rm->collision(c.kind == EventKind::Pair ? ref::Kind::Pair : ref::Kind::Plate, c.v_rel, c.r);
      }
    } both;
    both.m = &m;
    both.rm = &rm;
    e.set_observer(&both);
    e.reset_counters();
    const double t0 = e.time_cycles();
    std::vector<double> z, v;
    std::vector<ref::Real> zl(p.n), vl(p.n);
    const int samples = 20000;  // 2000 cycles
    for (int k = 0; k < samples; ++k) {
      e.advance_to_cycles(t0 + k / 10.0);
      m.sample(e);
      e.state(z, v);
      for (int i = 0; i < p.n; ++i) {
        zl[i] = z[i];
        vl[i] = v[i];
      }
      rm.sample(e.time_s(), zl, vl);
    }
    REQUIRE(e.counters().resting == 0);
    REQUIRE(e.counters().sticky == 0);
    REQUIRE(e.counters().stack == 0);
    // Sums of 2e4 samples (and ~1e6 collisions) in double against long double: relative round-off below
    // n ε = 2e4 · 1.1e-16 = 2e-12 for the samples, 1e6 · 1.1e-16 = 1e-10 for the dissipation; 1e-9 leaves
    // a margin of 10 over the worst case.
    const double eps = 1e-9;
    std::printf(
        "reference engine, one trajectory measured twice (%s): lambda %.15g / %.15g, P_diss %.15g / %.15g\n",
        std::string(law_name(law)).c_str(), m.lambda(), static_cast<double>(rm.lambda()), m.power_diss(),
        static_cast<double>(rm.power_diss()));
    CHECK(testing::rel(m.lambda(), static_cast<double>(rm.lambda()), eps));
    CHECK(testing::rel(m.zbar(), static_cast<double>(rm.zbar()), eps));
    CHECK(testing::rel(m.zcm_d(), static_cast<double>(rm.zcm_d()), eps));
    CHECK(testing::rel(m.mean_energy(), static_cast<double>(rm.energy()), eps));
    CHECK(testing::rel(m.power_diss(), static_cast<double>(rm.power_diss()), eps));
  }
}

namespace {

struct TableRow {
  std::string name;
  double lambda, lambda_err, zbar, zbar_err, tau, tau_err, pd, pd_err;
  int seeds;
};

std::vector<TableRow> read_table(const std::string& path) {
  std::vector<TableRow> rows;
  FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return rows;
  char line[4096];
  std::vector<std::string> head;
  while (std::fgets(line, sizeof line, f)) {
    std::vector<std::string> cells;
    std::string cur;
    for (const char* c = line; *c && *c != '\n'; ++c) {
      if (*c == ',') {
        cells.push_back(cur);
        cur.clear();
      } else {
        cur += *c;
      }
    }
    cells.push_back(cur);
    if (head.empty()) {
      head = cells;
      continue;
    }
    auto col = [&](const char* key) {
      for (size_t k = 0; k < head.size(); ++k)
        if (head[k] == key && k < cells.size()) return std::stod(cells[k]);
      return std::nan("");
    };
    rows.push_back({cells[0], col("lambda"), col("lambda_err"), col("zbar"), col("zbar_err"), col("tau_d_f"),
                    col("tau_d_f_err"), col("p_diss"), col("p_diss_err"), static_cast<int>(col("seeds"))});
  }
  std::fclose(f);
  return rows;
}

struct SeedStat {
  std::vector<double> x;
  double mean() const {
    double s = 0;
    for (double v : x) s += v;
    return s / static_cast<double>(x.size());
  }
  double err() const {
    const double m = mean();
    double s = 0;
    for (double v : x) s += (v - m) * (v - m);
    return std::sqrt(s / static_cast<double>(x.size() - 1) / static_cast<double>(x.size()));
  }
};

// One term of the statistic: t = (a − b) / sqrt(ea² + eb²) and its Welch–Satterthwaite degrees of freedom
// (errors from na and nb seeds).
struct Term {
  double t, nu;
};
Term welch(double a, double ea, int na, double b, double eb, int nb) {
  const double va = ea * ea, vb = eb * eb;
  const double nu = (va + vb) * (va + vb) / (va * va / (na - 1) + vb * vb / (nb - 1));
  return {(a - b) / std::sqrt(va + vb), nu};
}

// The q-quantile of Σ_j t_j², t_j independent Student t with ν_j degrees of freedom, by Monte Carlo (2e5
// replicas, fixed seed: the 99.75th percentile is then known to about ±2 % of its value, binomial error of
// the 500 replicas above it).
double sum_t2_quantile(const std::vector<double>& nus, double q) {
  std::mt19937_64 rng(99);
  std::normal_distribution<double> normal(0, 1);
  const int reps = 200000;
  std::vector<double> s(reps);
  for (int k = 0; k < reps; ++k) {
    double sum = 0;
    for (double nu : nus) {
      std::chi_squared_distribution<double> chi(nu);
      const double x = normal(rng) / std::sqrt(chi(rng) / nu);
      sum += x * x;
    }
    s[k] = sum;
  }
  std::nth_element(s.begin(), s.begin() + static_cast<long>(q * reps), s.end());
  return s[static_cast<long>(q * reps)];
}

}  // namespace

TEST_CASE("reference engine: short engine runs agree with the reference table within both errors") {
  // tests/data/reference_table.csv: λ, Z̄, τ_D f and P_diss at 12 fluidised points from the reference engine
  // (scripts/reference-table), each with the scatter over its seeds. Here the engine runs each point with
  // seeds 1..S (the paper protocol's warm-up, short measurements) and its error is its own seed scatter. For
  // each observable, Q = Σ_points t² with t = (engine − table) / sqrt(e_engine² + e_table²); for a correct
  // engine Q follows Σ t_ν² (Student t, Welch's ν per point), so Q above its 99.75th percentile fails the
  // observable: four observables, the whole test fails a correct engine with probability below
  // 4 · 0.25 % = 1 %. The same statistic then has to reject the engine's λ scaled by 1.03 and its P_diss
  // scaled by 1.05 (its resolving power).
  const auto table = read_table(std::string(MICROBED_TEST_DIR) + "/data/reference_table.csv");
  REQUIRE(table.size() == std::size(ref::kPoints));
  // 8 seeds of 800 cycles: λ to ~0.6 % and P_diss to ~0.3 % per point, so a 3 % shift of λ adds ~(3/0.7)²
  // ≈ 18 per point to Q (with the table's error), far above the percentile's ~50 over 12 points.
  const int seeds = 8;
  const double cycles = 800;
  std::vector<Term> t_lam, t_zb, t_tau, t_pd, t_lam3, t_pd5;
  for (size_t k = 0; k < table.size(); ++k) {
    const auto& pt = ref::kPoints[k];
    const TableRow& row = table[k];
    REQUIRE(row.name == pt.name);
    SeedStat lam, zb, tau, pd;
    for (int s = 1; s <= seeds; ++s) {
      Params p = ref::point_params(pt);
      p.seed = s;
      p.cycles = cycles;
      const RunResult r = run_protocol(p);
      lam.x.push_back(r.lambda);
      zb.x.push_back(r.zbar);
      tau.x.push_back(r.tau_d_f);
      pd.x.push_back(r.power_diss);
    }
    t_lam.push_back(welch(lam.mean(), lam.err(), seeds, row.lambda, row.lambda_err, row.seeds));
    t_zb.push_back(welch(zb.mean(), zb.err(), seeds, row.zbar, row.zbar_err, row.seeds));
    t_tau.push_back(welch(tau.mean(), tau.err(), seeds, row.tau, row.tau_err, row.seeds));
    t_pd.push_back(welch(pd.mean(), pd.err(), seeds, row.pd, row.pd_err, row.seeds));
    t_lam3.push_back(
        welch(1.03 * lam.mean(), 1.03 * lam.err(), seeds, row.lambda, row.lambda_err, row.seeds));
    t_pd5.push_back(welch(1.05 * pd.mean(), 1.05 * pd.err(), seeds, row.pd, row.pd_err, row.seeds));
    std::printf(
        "reference table, %s: lambda %.4f +- %.4f (table %.4f +- %.4f), P_diss %.5g +- %.2g (table %.5g "
        "+- %.2g)\n",
        pt.name, lam.mean(), lam.err(), row.lambda, row.lambda_err, pd.mean(), pd.err(), row.pd, row.pd_err);
  }
  auto judge = [](const char* what, const std::vector<Term>& terms) {
    double q = 0;
    std::vector<double> nus;
    for (const auto& t : terms) {
      q += t.t * t.t;
      nus.push_back(t.nu);
    }
    const double limit = sum_t2_quantile(nus, 0.9975);
    std::printf("reference table, %s: Q = %.2f over %zu points, 99.75th percentile %.2f\n", what, q,
                terms.size(), limit);
    return q <= limit;
  };
  CHECK(judge("lambda", t_lam));
  CHECK(judge("zbar", t_zb));
  CHECK(judge("tau_d_f", t_tau));
  CHECK(judge("P_diss", t_pd));
  // Resolving power: a 3 % error in λ and a 5 % error in P_diss fail.
  CHECK_FALSE(judge("lambda x 1.03", t_lam3));
  CHECK_FALSE(judge("P_diss x 1.05", t_pd5));
}
