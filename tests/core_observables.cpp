// The observables against values known by hand, not only "positive": λ, Z̄, ⟨z_cm⟩ and E of hand-made
// states; the dissipation rate over an interval holding one collision of known loss; and λ, Z̄, ⟨E⟩, P_diss
// and τ_D f of a run whose whole trajectory is known in closed form (a completely inelastic rod locked in
// its period-1 orbit: one impact per cycle at the phase cos φ = π/Γ, leaving at πg/ω); the r sequence
// against the collisions the engine reports.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "microbed/engine.hpp"
#include "microbed/measure.hpp"
#include "microbed/run.hpp"

using namespace microbed;

namespace {
bool rel(double a, double b, double eps) {
  return std::fabs(a - b) <= eps * std::max(std::fabs(a), std::fabs(b));
}
}  // namespace

TEST_CASE("observables of a hand-made state: λ, Z̄, ⟨z_cm⟩ and E by hand") {
  Params p;  // N = 3 below; Γ = 10, A0 = 1 d: lengths in units of A0Γ = 0.1 m
  p.n = 3;
  p.law = Law::Crc;
  Engine e(p);
  // At t = 0 the plate is at 0. Rod bottoms (z* = z - d/2 - i d) at 0.002, 0.013 and 0.041 m:
  // gaps 0.002, 0.011, 0.028 m.
  const double d = kD;
  const std::vector<double> zs{0.002, 0.013, 0.041};
  std::vector<double> z, v{0.01, -0.02, 0.03};
  for (int i = 0; i < 3; ++i) z.push_back(zs[i] + 0.5 * d + i * d);
  e.set_state(0.0, z, v);
  Measurement m(p);
  m.sample(e);
  const double scale = p.a0_gamma();  // 0.1 m
  // λ = z_N* - z_1* = 0.041 - 0.002; Z̄ = mean z* = 0.056/3; z_cm = mean z (in d) = (0.056 + 3 d/2 + 3 d)/3.
  // Round-off of a few additions of numbers ~0.05: 1e-15 relative is the scale; 1e-13 allows it.
  CHECK(rel(m.lambda(), 0.039 / scale, 1e-13));
  CHECK(rel(m.zbar(), 0.056 / 3 / scale, 1e-13));
  CHECK(rel(m.zcm_d(), (0.056 + 4.5 * d) / 3 / d, 1e-13));
  // E = Σ v²/2 + g z* (per unit rod mass).
  const double g = p.g();
  const double en = 0.5 * (0.01 * 0.01 + 0.02 * 0.02 + 0.03 * 0.03) + g * 0.056;
  CHECK(rel(e.energy(), en, 1e-13));
  CHECK(rel(m.mean_energy(), en, 1e-13));
  // One more sample, rods at rest stacked on the plate: λ = 0, Z̄ = 0; the means are the two averages.
  e.set_state(0.0, {0.5 * d, 1.5 * d, 2.5 * d}, {0, 0, 0});
  m.sample(e);
  CHECK(rel(m.lambda(), 0.5 * 0.039 / scale, 1e-13));
  CHECK(rel(m.zbar(), 0.5 * 0.056 / 3 / scale, 1e-13));
  CHECK(rel(m.mean_energy(), 0.5 * en, 1e-13));
}

TEST_CASE("observables: the dissipation rate over an interval holding one pair collision of known loss") {
  Params p;
  p.n = 2;
  p.law = Law::Crc;
  p.r_c = 0.5;
  p.g_scale = 1e-4;
  Engine e(p);
  // Two rods high above the plate approaching at Δ = 0.02 m/s across a gap of 0.001 m: they collide at
  // t = 0.05 s (gravity moves both alike), nothing else happens for seconds.
  const double d = kD, zc = 0.5;
  e.set_state(0.0, {zc, zc + d + 0.001}, {0.01, -0.01});
  Measurement m(p);
  e.set_observer(&m);
  m.sample(e);            // opens the interval
  const double dt = 0.1;  // s
  e.advance_to_cycles(dt / p.period());
  REQUIRE(e.counters().pair == 1);
  m.sample(e);
  // Loss (1 - r²) Δ²/4 per unit rod mass: 0.75 × 4e-4 / 4 = 7.5e-5 J/kg over 0.1 s.
  const double loss = (1 - 0.25) * 0.02 * 0.02 / 4;
  CHECK(rel(e.counters().d_pair, loss, 1e-12));
  CHECK(rel(m.power_diss(), loss / dt, 1e-9));  // Δt from cycles and back: a few ulp of 1e-1 s
  // The observer saw that one collision with the law's r.
  CHECK(m.n_coll == 1);
  CHECK(m.sum_r == 0.5);
}

TEST_CASE("observables of a locked completely inelastic rod: Z̄, λ, ⟨E⟩, P_diss and τ_D f in closed form") {
  // r = 0, Γ = 3.5 (inside the period-1 locking window 3.297 … 3.724, tests/core_orbits.cpp), g: the rod
  // lands at the phase cos φ = π/Γ (sin φ > 1/Γ there: the plate pulls away faster than g, so it leaves
  // at once) with the plate's speed A0ω cos φ = πg/ω, flies exactly one period and lands at -πg/ω. So E in
  // flight is (πg/ω)²/2 + g A0 sin φ, each impact dissipates (2πg/ω)²/2, once per cycle, and τ_D f = E /
  // loss. The phase locks geometrically (a 1-D impact map with a stable fixed point): after the 3000
  // warm-up impacts the run is the closed form up to the root search's acceptance (F ≤ 1e-13 m, i.e.
  // 1e-11 of A0; measured 1.3e-12 relative on E), so 1e-10 is the tolerance.
  const double gamma = 3.5;
  Params p = scenario::single_rod(Law::Crc, 0.0, gamma, 1.0);
  p.warmup = 3000;
  p.cycles = 50;
  p.contact = Contact::Merge;  // named (nothing lasts here: one impact per cycle)
  const RunResult r = run_protocol(p);
  REQUIRE(r.collisions == 50);  // one impact per cycle, every cycle of the window
  CHECK(r.resting_events == 0);
  const double g = p.g(), w = p.omega(), a0 = p.a0_m(), T = p.period();
  const double cphi = kPi / gamma, sphi = std::sqrt(1 - cphi * cphi), phi = std::atan2(sphi, cphi);
  const double v_out = kPi * g / w;
  const double en = 0.5 * v_out * v_out + g * a0 * sphi;
  const double loss = 0.5 * (2 * v_out) * (2 * v_out);
  constexpr double kTol = 1e-10;
  CHECK(rel(r.mean_energy, en, kTol));
  CHECK(rel(r.power_diss, loss / T, kTol));
  CHECK(rel(r.tau_d_f, en / loss, kTol));
  CHECK(rel(r.power_in, r.power_diss, kTol));  // periodic: no net change of E over whole cycles
  // Z̄: the samples at the phases 2πk/10 see the parabola z*(τ) = A0 sin φ + v_out τ - g τ²/2, τ the
  // time since the impact; λ = 0 for one rod.
  double zsum = 0;
  for (int k = 0; k < 10; ++k) {
    double dph = 2 * kPi * k / 10 - phi;
    if (dph < 0) dph += 2 * kPi;
    const double tau = dph / w;
    zsum += a0 * sphi + v_out * tau - 0.5 * g * tau * tau;
  }
  CHECK(rel(r.zbar, zsum / 10 / (a0 * gamma), kTol));
  CHECK(r.lambda == 0);
  CHECK(r.mean_r == 0);
}

TEST_CASE("batch means of a known sequence: every sample in its batch, exact means and error") {
  // x_t = t for t = 0 … 255. Batches start at size 1 and double (pairs merged) whenever 64 are full, so
  // 256 samples end as 32 batches of 8: batch j holds t = 8j … 8j+7, mean 8j + 3.5. Their sample variance
  // is 64 × var(0 … 31) = 64 × 88 = 5632, so the error is sqrt(5632 / 32) = sqrt(176). All exact in
  // doubles (sums of small integers and halves) but the square root.
  BatchMean b;
  for (int t = 0; t < 256; ++t) b.add(t);
  REQUIRE(b.batch_size() == 8);
  REQUIRE(b.batches().size() == 32);
  for (int j = 0; j < 32; ++j) CHECK(b.batches()[static_cast<std::size_t>(j)] == 8.0 * j + 3.5);
  CHECK(b.count() == 256);
  CHECK(b.mean() == 127.5);
  CHECK(rel(b.error(), std::sqrt(176.0), 1e-15));
  // Four more samples: a partial batch counts in the mean, not in the batches.
  for (int t = 256; t < 260; ++t) b.add(t);
  CHECK(b.batches().size() == 32);
  CHECK(b.mean() == (255.0 * 256 / 2 + 256 + 257 + 258 + 259) / 260);
}

TEST_CASE("histogram: known values in known bins, the edges, out of range, density") {
  Histogram h(0, 1, 10);
  for (double x : {0.0, 0.05, 0.0999, 0.1, 0.15, 0.55, 0.999, 1.0, -0.1, 1.1}) h.add(x);
  const std::vector<double> want{3, 2, 0, 0, 0, 1, 0, 0, 0, 2};  // 0.1 opens bin 1; 1.0 = hi is in bin 9
  for (int b = 0; b < 10; ++b)
    CHECK(h.counts[static_cast<std::size_t>(b)] == want[static_cast<std::size_t>(b)]);
  CHECK(h.total == 8);
  CHECK(h.below == 1);
  CHECK(h.above == 1);
  // Density: count / (all values, out of range included, × bin width): 3 / (10 × 0.1).
  CHECK(rel(h.density(0), 3.0, 1e-15));
  CHECK(rel(h.center(9), 0.95, 1e-15));
}

namespace {
// Hands every collision to the measurement and keeps a copy.
struct Tee : CollisionObserver {
  Measurement* m;
  std::vector<Collision> all;
  explicit Tee(Measurement* meas) : m(meas) {}
  void on_collision(const Collision& c) override {
    all.push_back(c);
    m->on_collision(c);
  }
};
}  // namespace

TEST_CASE(
    "r sequence: the r of every collision in collision order, those the TC guard made elastic included") {
  // N = 10, Γ = 10, VDRC at g with t_c fixed at 1e-3 s (1/60 of a cycle), so that the guard makes many
  // collisions elastic; contact model elastic and no resting rule, so no landing ends in rest.
  Params p;
  p.g_scale = 1;
  p.set_tc(1e-3);
  p.contact = Contact::Elastic;
  p.resting = Resting::Off;
  p.seed = 5;
  Engine e(p);
  Measurement m(p, true);
  Tee tee(&m);
  e.set_observer(&tee);
  e.advance_to_cycles(50);
  std::size_t n_tc = 0, n_rest = 0;
  for (const Collision& c : tee.all) {
    n_tc += c.tc_elastic;
    n_rest += c.rested;
  }
  MESSAGE(tee.all.size() << " collisions, " << n_tc << " made elastic by the guard, " << n_rest << " rests");
  REQUIRE(n_rest == 0);
  REQUIRE(n_tc > 100);
  REQUIRE(m.r_sequence.size() == tee.all.size());
  // The sequence holds the very values the engine applied: exact equality, element by element.
  std::size_t differ = 0;
  for (std::size_t k = 0; k < tee.all.size(); ++k) differ += m.r_sequence[k] != tee.all[k].r;
  CHECK(differ == 0);
  CHECK_FALSE(m.r_sequence_truncated);
}
