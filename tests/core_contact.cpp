// The guard and the contact model: t_c scaled with the column's time unit keeps CRC exactly g-invariant;
// the default contact model (lasting) gives pure TC's results wherever pure TC gets through, and acts
// where it cannot (a chattering contact); the options and the JSON say which rule was in force.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core_helpers.hpp"
#include "microbed/options.hpp"
#include "microbed/run.hpp"

using namespace microbed;

namespace {

// The statistical comparisons run in the release suite only: under the sanitizers they would take minutes
// and exercise no code path the unit cases here do not.
#ifdef MICROBED_SANITIZED
constexpr bool kStatisticsSkipped = true;
#else
constexpr bool kStatisticsSkipped = false;
#endif

// λ, Z̄ and τ_D f averaged over seeds 1..S, each with its standard error: the larger of two estimates. (a) A
// run's batch-means error times its error_correlation_factor (the batch-means bias for a state correlated
// over τ_D f, >= 1), pooled over independent seeds as sqrt(Σ e_i²) / S; (b) the seed-to-seed standard error
// sd / sqrt(S). (b) matters where the column has several coexisting states (N = 10 at Γ = 1.5: λ ≈ 1.84 and
// ≈ 1.09), between which a run's batch means know nothing.
struct Pooled {
  double lambda = 0, lambda_err = 0, zbar = 0, zbar_err = 0, tau = 0, tau_err = 0;
  double guard_share = 0;  // largest guard_dissipation_fraction of the seeds
  std::uint64_t merges = 0, resting = 0;
};

double seed_se(const std::vector<double>& x) {
  const double n = static_cast<double>(x.size());
  double m = 0, v = 0;
  for (double a : x) m += a / n;
  for (double a : x) v += (a - m) * (a - m) / (n - 1);
  return std::sqrt(v / n);
}

Pooled pooled(Params p, int seeds) {
  Pooled o;
  std::vector<double> ls, zs, ts;
  for (int s = 1; s <= seeds; ++s) {
    p.seed = static_cast<std::uint64_t>(s);
    const RunResult r = run_protocol(p);
    ls.push_back(r.lambda);
    zs.push_back(r.zbar);
    ts.push_back(r.tau_d_f);
    const double f = std::max(1.0, r.error_correlation_factor);
    o.lambda += r.lambda / seeds;
    o.zbar += r.zbar / seeds;
    o.tau += r.tau_d_f / seeds;
    o.lambda_err += std::pow(f * r.lambda_err / seeds, 2);
    o.zbar_err += std::pow(f * r.zbar_err / seeds, 2);
    o.tau_err += std::pow(f * r.tau_d_f_err / seeds, 2);
    o.guard_share = std::max(o.guard_share, r.guard_dissipation_fraction);
    o.merges += r.merges;
    o.resting += r.resting_events;
  }
  o.lambda_err = std::max(std::sqrt(o.lambda_err), seed_se(ls));
  o.zbar_err = std::max(std::sqrt(o.zbar_err), seed_se(zs));
  o.tau_err = std::max(std::sqrt(o.tau_err), seed_se(ts));
  return o;
}

// |a - b| within k combined standard errors, for λ, Z̄ and τ_D f; returns how many of the three failed.
int differ(const Pooled& a, const Pooled& b, double k) {
  using microbed::testing::k_sigma;
  int bad = 0;
  bad += !(std::fabs(a.lambda - b.lambda) <= k_sigma(a.lambda_err, b.lambda_err, k));
  bad += !(std::fabs(a.zbar - b.zbar) <= k_sigma(a.zbar_err, b.zbar_err, k));
  bad += !(std::fabs(a.tau - b.tau) <= k_sigma(a.tau_err, b.tau_err, k));
  return bad;
}

Params short_run(Law law, int n, double gamma, double g_scale, double cycles, double warmup) {
  Params p = testing::column_params(law, n, gamma, g_scale);
  p.cycles = cycles;
  p.warmup = warmup;
  return p;
}

}  // namespace

TEST_CASE("t_c: scaled with sqrt(d/g) by default, fixed by --tc, off with --tc 0") {
  Params p;
  p.g_scale = 1e-4;
  CHECK(p.tc_rule == TcRule::Scaled);
  // Relative (testing::rel): t_c is far below 1 s, where doctest's Approx would compare absolutely; 1e-12 is
  // round-off of sqrt and two products.
  CHECK(testing::rel(p.tc_s(), 1e-5, 1e-12));
  p.g_scale = 1;
  CHECK(testing::rel(p.tc_s(), 1e-7, 1e-12));
  p.g_scale = 1e-2;
  CHECK(testing::rel(p.tc_s(), 1e-6, 1e-12));
  // In the column's own time unit sqrt(d/g) the guard is the same at every g.
  const double unit_g = std::sqrt(kD / kG0), unit_mg = std::sqrt(kD / (1e-4 * kG0));
  p.g_scale = 1;
  const double at_g = p.tc_s() / unit_g;
  p.g_scale = 1e-4;
  CHECK(testing::rel(p.tc_s() / unit_mg, at_g, 1e-12));

  cli::apply_option(p, "tc", "3e-6");
  CHECK(p.tc_rule == TcRule::Fixed);
  CHECK(p.tc_s() == 3e-6);
  const auto j = params_to_json(p);
  CHECK(j["tc"].get<double>() == 3e-6);
  CHECK(j["tc_rule"].get<std::string>() == "fixed");
  cli::apply_option(p, "tc", "0");
  CHECK(p.tc_rule == TcRule::Off);
  CHECK(p.tc_s() == 0);
  CHECK(params_to_json(p)["tc_rule"].get<std::string>() == "off");
  CHECK(params_to_json(Params{})["tc_rule"].get<std::string>() == "scaled");
  CHECK(params_to_json(Params{})["contact"].get<std::string>() == "lasting");
}

TEST_CASE("t_c and contact: bad values are refused naming the value and what is allowed") {
  Params p;
  for (const char* bad : {"-1e-6", "nan", "2", "inf", "x"}) {
    CAPTURE(bad);
    try {
      cli::apply_option(p, "tc", bad);
      FAIL("accepted");
    } catch (const cli::UsageError& e) {
      const std::string m = e.what();
      CHECK(m.find("--tc") != std::string::npos);
      CHECK(m.find(bad) != std::string::npos);
    }
  }
  try {
    cli::apply_option(p, "contact", "sticky");
    FAIL("accepted");
  } catch (const cli::UsageError& e) {
    const std::string m = e.what();
    for (const char* name : {"sticky", "lasting", "merge", "elastic"})
      CHECK(m.find(name) != std::string::npos);
  }
  CHECK_THROWS_AS(cli::apply_option(p, "resting", "never"), cli::UsageError);
  CHECK_THROWS_AS(cli::apply_option(p, "fast-math", "maybe"), cli::UsageError);
  CHECK(p.tc_rule == TcRule::Scaled);  // nothing was half-applied
}

TEST_CASE("contact lasting: an impact through a touching block at one instant stays elastic, as in pure TC") {
  // Ten touching rods fall onto a still plate at 0.1 m/s: the impact runs up the block at one instant. Pure
  // TC and the default must give the same bits (no merge, no rest); merge-everything rests the block.
  auto run = [](Contact c) {
    Params p;
    p.n = 10;
    p.law = Law::Crc;
    p.a0 = 0;  // still plate
    p.g_scale = 1;
    p.contact = c;
    p.validate = true;
    Engine e(p);
    std::vector<double> z(10), v(10, -0.1);
    for (int i = 0; i < 10; ++i) z[i] = 0.5 * kD + 1e-4 + i * kD;
    e.set_state(0.0, z, v);
    e.advance_collisions(200);
    std::vector<double> zo, vo;
    e.state(zo, vo);
    return std::make_tuple(zo, vo, e.counters().sticky, e.counters().resting, e.counters().tc_elastic);
  };
  const auto [za, va, ma, ra, ta] = run(Contact::Lasting);
  const auto [zb, vb, mb, rb, tb] = run(Contact::Elastic);
  CHECK(ta > 0);  // the guard did flag the cascade
  CHECK(ma == 0);
  CHECK(za == zb);
  CHECK(va == vb);
  CHECK(ma == mb);
  CHECK(ra == rb);
  const auto [zm, vm, mm, rm, tm] = run(Contact::Merge);
  CHECK(mm + rm > 0);  // the old model treats the same cascade as a lasting contact
}

TEST_CASE("contact lasting: a rod chattering on the plate becomes a lasting contact and rests") {
  // CRC r = 0.5 on a still plate without the resting rule: impacts pile up (each flight half the previous),
  // the guard makes them elastic once they come within t_c, and pure TC then chatters at ~1/t_c forever.
  // The lasting model engages once a window of one 'cycle' (2π sqrt(d/g) ≈ 0.2 s) has seen that rate
  // (~1/t_c = 1e7 per s, 2e6 per cycle, above lasting_rate), then sees the chain of flagged collisions
  // outlast lasting_span t_c and rests the rod: no collision after that.
  auto run = [](Contact c, double cycles) {
    Params p = scenario::single_rod(Law::Crc, 0.5, 1.0, 1.0);
    p.a0 = 0;
    p.resting = Resting::Off;
    p.contact = c;
    Engine e(p);
    e.set_state(0.0, {0.5 * kD + 1e-3}, {0.0});
    e.advance_to_cycles(cycles);
    return e.counters();
  };
  const Counters lasting2 = run(Contact::Lasting, 2), lasting4 = run(Contact::Lasting, 4);
  const Counters elastic = run(Contact::Elastic, 4);
  CHECK(lasting2.resting == 1);
  CHECK(lasting4.collisions == lasting2.collisions);  // at rest from the second cycle on
  CHECK(lasting2.d_rest > 0);
  CHECK(elastic.resting == 0);
  CHECK(elastic.collisions > 3 * lasting4.collisions);  // pure TC chatters on: ~2e6 collisions per cycle
}

namespace {
struct Recorder : CollisionObserver {
  std::vector<Collision> all;
  void on_collision(const Collision& c) override { all.push_back(c); }
};
}  // namespace

TEST_CASE("contact-model dissipation: a rest costs u²/2, a merge of two rods Δ²/4, each in its own share") {
  // The chattering rod above ends in rest: its relative kinetic energy at that landing, u²/2, is d_rest.
  {
    Params p = scenario::single_rod(Law::Crc, 0.5, 1.0, 1.0);
    p.a0 = 0;
    p.resting = Resting::Off;
    p.lasting_rate = 100;
    Engine e(p);
    Recorder rec;
    e.set_observer(&rec);
    e.set_state(0.0, {0.5 * kD + 1e-3}, {0.0});
    e.advance_to_cycles(2);
    double u_rest = -1;
    for (const auto& c : rec.all)
      if (c.rested) u_rest = c.v_rel;
    REQUIRE(u_rest >= 0);
    // Relative: d_rest is ~1e-13 J/kg here, far below Approx's absolute epsilon; 1e-12 is round-off of u²/2.
    CHECK(testing::rel(e.counters().d_rest, 0.5 * u_rest * u_rest, 1e-12));
    CHECK(e.counters().d_rest < e.counters().d_plate);
    CHECK(e.counters().d_merge == 0);
  }
  // Rod 0 bounces off a still plate into rod 1 within t_c (1 s here): contact model merge makes that a
  // merge of two single rods, dissipating μΔ²/2 with μ = 1/2; with r = 1 nothing else dissipates.
  {
    Params q;
    q.n = 2;
    q.law = Law::Crc;
    q.r_c = 1;
    q.a0 = 0;
    q.g_scale = 1;
    q.contact = Contact::Merge;
    q.resting = Resting::Off;  // (with t_c = 1 s the resting rule would rest rod 0 on the plate)
    q.set_tc(1.0);
    q.validate = true;
    Engine m(q);
    Recorder rec;
    m.set_observer(&rec);
    m.set_state(0.0, {0.5 * kD + 1e-4, 0.5 * kD + 1e-4 + kD + 2e-3}, {-0.1, -0.1});
    m.advance_collisions(2);
    REQUIRE(rec.all.size() == 2);
    CHECK(rec.all[0].kind == EventKind::Plate);
    CHECK(rec.all[1].kind == EventKind::Pair);
    CHECK(rec.all[1].rested);  // merged
    const double delta = rec.all[1].v_rel;
    CHECK(m.counters().sticky == 1);
    // Relative: Δ²/4 is ~1e-2 J/kg or less; 1e-12 is round-off of a few products and sums.
    CHECK(testing::rel(m.counters().d_merge, 0.25 * delta * delta, 1e-12));
    CHECK(testing::rel(m.counters().d_merge, m.counters().d_pair + m.counters().d_plate, 1e-12));
  }
}

// Tolerance of the statistical comparisons below: a correct model should fail a whole test case with
// probability under 1 %. With m comparisons of Gaussian differences at k combined standard errors that is
// m · erfc(k / sqrt 2): k = 4 gives 6.3e-5 per comparison, under 1 % for up to 150. (Where the two runs
// share every bit, as pure TC and the default do wherever the default never engages, the difference is 0.)
constexpr double kK = 4.0;

namespace {
// Checks that a and b agree within kK standard errors (differ() == 0); returns differ().
int check_agree(const Pooled& a, const Pooled& b) {
  CAPTURE(a.lambda);
  CAPTURE(b.lambda);
  CAPTURE(a.tau);
  CAPTURE(b.tau);
  const int d = differ(a, b, kK);
  CHECK(d == 0);
  return d;
}
}  // namespace

TEST_CASE("CRC is g-invariant at fixed Gamma with the default guard and contact model (g vs 1e-4 g)" *
          doctest::skip(kStatisticsSkipped)) {
  // r = 0.92, N = 10: 7 Γ × 3 observables = 21 comparisons, seeds 1-4, 1000 cycles after 3000 collisions
  // per rod. The old default (t_c fixed at 1e-5 s, every flagged collision merged) fails this at Γ = 1.5
  // and 2 (λ 6 % low at g, a locked state at 1e-4 g): see docs/MODEL.md.
  int bad = 0;
  for (double gamma : {1.5, 2.0, 3.0, 5.0, 10.0, 20.0, 50.0}) {
    const Pooled a = pooled(short_run(Law::Crc, 10, gamma, 1.0, 1000, 3000), 4);
    const Pooled b = pooled(short_run(Law::Crc, 10, gamma, 1e-4, 1000, 3000), 4);
    CAPTURE(gamma);
    bad += check_agree(a, b);
    CHECK(a.lambda_err < 0.05 * a.lambda);  // resolving power: errors of a few per cent at most
  }
  CHECK(bad == 0);
}

TEST_CASE("contact model lasting equals pure TC wherever pure TC gets through (N = 10 and cheap N = 30)" *
          doctest::skip(kStatisticsSkipped)) {
  // CRC and VDRC, g and 1e-4 g, Γ = 1.5, 2, 10 at N = 10; N = 30 where pure TC takes under ~2 s per 500
  // cycles here (the dense VDRC points at Γ <= 2 take 20-70 s: docs/MODEL.md has their measurement).
  // Seeds 1-3, 600 cycles after 3000 collisions per rod; <= 36 points × 3 observables.
  struct Pt {
    Law law;
    int n;
    double gamma, g;
  };
  std::vector<Pt> pts;
  for (Law law : {Law::Crc, Law::Vdrc})
    for (double g : {1.0, 1e-4})
      for (double gamma : {1.5, 2.0, 10.0}) pts.push_back({law, 10, gamma, g});
  for (double g : {1.0, 1e-4}) {
    pts.push_back({Law::Crc, 30, 1.5, g});
    pts.push_back({Law::Crc, 30, 2.0, g});
    pts.push_back({Law::Crc, 30, 10.0, g});
    pts.push_back({Law::Vdrc, 30, 10.0, g});
  }
  pts.push_back({Law::Vdrc, 30, 2.0, 1e-4});
  int bad = 0, engaged = 0;
  for (const Pt& q : pts) {
    Params p = short_run(q.law, q.n, q.gamma, q.g, 600, 3000);
    const Pooled a = pooled(p, 3);
    p.contact = Contact::Elastic;
    const Pooled b = pooled(p, 3);
    CAPTURE(law_name(q.law));
    CAPTURE(q.n);
    CAPTURE(q.gamma);
    CAPTURE(q.g);
    bad += check_agree(a, b);
    engaged += a.merges > 0;
  }
  MESSAGE("points where the lasting treatment merged anything: " << engaged << " of " << pts.size());
  CHECK(bad == 0);
  // Resolving power: the same comparison catches the old merge-everything model at the point where it
  // locks the column (CRC, N = 10, Γ = 1.5, 1e-4 g: λ 0.10 against pure TC's 1.84).
  Params p = short_run(Law::Crc, 10, 1.5, 1e-4, 600, 3000);
  p.contact = Contact::Merge;
  const Pooled m = pooled(p, 3);
  p.contact = Contact::Elastic;
  const Pooled e = pooled(p, 3);
  CHECK(differ(m, e, kK) > 0);
}

TEST_CASE("contact lasting: a dense VDRC column's burst does not engage it at the default rate (3e4 did)") {
  // VDRC, N = 30, Γ = 1.5, g, seed 2: pure TC gets through (a full 500-cycle run in ~15 s), but its
  // collision rate comes in bursts of up to ~2e5 per rod per cycle (one here within 8 cycles). The old
  // threshold, 3e4, engaged the treatment in such bursts and moved λ, Z̄, τ_D f (docs/MODEL.md); the
  // default, 3e5, lies between these bursts and the hard regime's sustained 2-5e5 per window, and the run
  // is pure TC bit for bit.
  Params p = short_run(Law::Vdrc, 30, 1.5, 1.0, 8, 3000);
  p.seed = 2;
  const RunResult d = run_protocol(p);
  Params q = p;
  q.contact = Contact::Elastic;
  const RunResult e = run_protocol(q);
  CHECK(d.lasting_switched_on == 0);
  CHECK(d.merges == 0);
  CHECK(d.collisions == e.collisions);
  CHECK(d.lambda == e.lambda);
  CHECK(d.zbar == e.zbar);
  CHECK(d.tau_d_f == e.tau_d_f);
  // Resolving power: at the old threshold the same burst engages it and the result moves.
  q = p;
  q.lasting_rate = 3e4;
  const RunResult o = run_protocol(q);
  CHECK(o.lasting_switched_on >= 1);
  CHECK(o.merges > 0);
  CHECK(o.lambda < 0.5 * e.lambda);
}

TEST_CASE("validating mode through the lasting treatment: every event checked while clusters merge") {
  // The dense VDRC burst above at the old threshold 3e4 (N = 30, Γ = 1.5, g, seed 2, 8 cycles), where the
  // treatment switches on and merges rods, run with --validate: the order of events, overlaps, the plate and
  // the energy ledger are checked after every event (a violation throws ValidationError and fails the case).
  Params p = short_run(Law::Vdrc, 30, 1.5, 1.0, 8, 3000);
  p.seed = 2;
  p.lasting_rate = 3e4;
  p.validate = true;
  RunResult o;
  REQUIRE_NOTHROW(o = run_protocol(p));
  MESSAGE("validated through the lasting treatment: switched on "
          << o.lasting_switched_on << " times, " << o.merges << " merges, engaged "
          << o.lasting_engaged_fraction << " of the time, worst ledger error " << o.worst_ledger_error);
  // The window really holds the path under test: the treatment engaged and merged rods.
  CHECK(o.lasting_switched_on >= 1);
  CHECK(o.merges > 0);
  CHECK(o.lasting_engaged_fraction > 0);
  CHECK(o.d_merge > 0);
  // The validator looked (its worst ledger error is recorded only when it runs) and found the ledger within
  // its bound (1e-9 relative, Engine::validate_after).
  CHECK(o.worst_ledger_error > 0);
  CHECK(o.worst_ledger_error < 1e-9);
}

TEST_CASE("the hard regime engages the lasting treatment and says how much of the result it set") {
  // N = 50, Γ = 1.5, 1e-4 g, VDRC (pure TC makes 2-5e5 collisions per rod in every cycle here); a short run.
  Params p = scenario::hard_regime();
  p.cycles = 20;
  const RunResult r = run_protocol(p);
  CHECK(r.merges > 0);
  CHECK(r.lasting_engaged_fraction > 0.5);
  CHECK(r.lasting_switched_on >= 1);
  CHECK(r.guard_dissipation_fraction > 0.01);
  CHECK(r.guard_dissipation_fraction <= 1.0);
  // Relative (energies at 1e-4 g are far below 1 J/kg); 1e-9 covers the division and product through which
  // the fraction and the power pass, and the duration's rounding.
  CHECK(testing::rel(r.d_merge + r.d_rest + r.d_stack,
                     r.guard_dissipation_fraction * r.power_diss * p.cycles * p.period(), 1e-9));
  bool warned = false;
  for (const auto& w : r.warnings) warned |= w.find("contact model") != std::string::npos;
  CHECK(warned);
}

TEST_CASE("the hard regime: once engaged, the treatment stays on through the column's lulls" *
          doctest::skip(kStatisticsSkipped)) {
  // The whole protocol of the preset (200 cycles). The treatment switches off only when no rod rests on the
  // base and the rate has stayed below the off rate for several windows: before that rule it switched off in
  // every lull (6 times in these 200 cycles) and met each following burst in pure TC, ~8e6 collisions per
  // cycle for a cycle or more (113 million collisions in all instead of 37 million).
  const RunResult r = run_protocol(scenario::hard_regime());
  MESSAGE("switched on " << r.lasting_switched_on << ", off " << r.lasting_switched_off << "; "
                         << r.collisions << " collisions; engaged " << r.lasting_engaged_fraction);
  CHECK(r.lasting_switched_off == 0);
  CHECK(r.lasting_engaged_fraction > 0.95);
  CHECK(r.collisions < 50000000);
}
