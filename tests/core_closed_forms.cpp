// Closed forms of one rod on the plate (docs/PHYSICS.md §10): the linear stability of CRC's period-1
// orbit, the mean impact energy at high Γ, and the time-averaged height distribution between impacts.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core_helpers.hpp"

using namespace microbed;

namespace {

struct Tap : CollisionObserver {
  std::vector<Collision> seen;
  void on_collision(const Collision& c) override { seen.push_back(c); }
};

// The next `count` plate impacts of engine e (their collision records and the rod's velocity after).
std::vector<Collision> plate_impacts(Engine& e, long count) {
  Tap tap;
  e.set_observer(&tap);
  std::vector<Collision> out;
  out.reserve(count);
  for (long guard = 0; static_cast<long>(out.size()) < count && guard < 200 * count; ++guard) {
    tap.seen.clear();
    if (e.step() == EventKind::None) break;
    for (const auto& c : tap.seen)
      if (c.kind == EventKind::Plate) out.push_back(c);
  }
  e.set_observer(nullptr);
  return out;
}

double ulp(double x) {
  return std::nextafter(std::fabs(x), INFINITY) - std::fabs(x);
}

// Batch-means standard error of the mean of x (32 batches): the impacts' values are correlated over
// ~1/(1 − r²) impacts, far fewer than a batch holds.
double batch_error(const std::vector<double>& x) {
  const int nb = 32;
  const size_t len = x.size() / nb;
  std::vector<double> means(nb, 0.0);
  double all = 0;
  for (int b = 0; b < nb; ++b) {
    for (size_t k = 0; k < len; ++k) means[b] += x[b * len + k];
    means[b] /= static_cast<double>(len);
    all += means[b];
  }
  all /= nb;
  double var = 0;
  for (double m : means) var += (m - all) * (m - all);
  return std::sqrt(var / (nb - 1) / nb);
}

}  // namespace

TEST_CASE(
    "closed form: CRC period-1 orbit, deviations contract by e^2 per impact in the orbit's invariant form") {
  // docs/PHYSICS.md §10.1: linearised about the orbit, the return map of (δt, δW) (impact time, velocity
  // after) is J = [[1, (1+e)/g], [(1+e) a*, e² + (1+e)² a*/g]] with a* = −A0ω² sin φ*: det J = e²,
  // tr J = 1 + e² − (1+e)² Γ sin φ*. Where the eigenvalues are complex (((1−e)/(1+e))² < Γ sin φ* < 1),
  // J/e is conjugate to a rotation and q(δ) = c δt² + (d − a) δt δW − b δW² (J = [[a, b], [c, d]]) obeys
  // q(J δ) = e² q(δ): every impact multiplies q by e² exactly, at any Γ, e and g.
  // Two points inside each e's complex window: e = 0.92: 0.131 < Γ < 1.008; e = 0.6: 0.785 < Γ < 1.272.
  for (double e_r : {0.92, 0.6}) {
    for (double g_scale : {1.0, 1e-4}) {
      for (double gamma : e_r > 0.9 ? std::vector<double>{0.4, 0.8} : std::vector<double>{0.9, 1.2}) {
        CAPTURE(e_r);
        CAPTURE(g_scale);
        CAPTURE(gamma);
        Params p = scenario::single_rod(Law::Crc, e_r, gamma, g_scale);
        p.set_tc(0);  // impacts a period apart: no guard needed
        const double g = p.g(), w = p.omega(), period = p.period();
        const double cphi = kPi * (1 - e_r) / ((1 + e_r) * gamma);
        const double phi = std::acos(cphi), sphi = std::sin(phi);
        const double w_star = kPi * g / w;  // velocity after impact on the orbit
        const double a_star = -p.a0_m() * w * w * sphi;
        const double ja = 1, jb = (1 + e_r) / g, jc = (1 + e_r) * a_star,
                     jd = e_r * e_r + (1 + e_r) * (1 + e_r) * a_star / g;
        const double tr = ja + jd;
        REQUIRE(tr * tr < 4 * e_r * e_r);  // complex eigenvalues at these points
        auto q = [&](double dt, double dw) { return jc * dt * dt + (jd - ja) * dt * dw - jb * dw * dw; };
        // Launch off the orbit: at its phase with 1e-4 more speed (linear regime: the quadratic terms are
        // ~1e-4 of the linear ones).
        Engine eng(p);
        const double z0 = p.a0_m() * std::sin(phi) + 0.5 * kD + 1e-12;
        eng.set_state(phi / (2 * kPi), {z0}, {(1 + 1e-4) * w_star});
        const auto imp = plate_impacts(eng, 60);
        REQUIRE(imp.size() == 60);
        std::vector<double> qs;
        for (const auto& c : imp) {
          // δt from the impact's phase (its time mod one period), δW from the velocity after.
          const double ph = std::fmod(c.t_cycles, 1.0) * 2 * kPi;
          const double dt = (ph - phi) / w;
          const double w_after = c.v_below + c.r * (c.v_below - c.v_above);
          qs.push_back(q(dt, w_after - w_star));
        }
        // Over 40 impacts q must fall by e^80 (0.92: 1.3e-3; 0.6: 1e-18, too far for the clock's
        // resolution: 0.6 uses 10 impacts). Each ratio q_{k+1}/q_k equals e² up to the quadratic terms
        // (relative 1e-4 · e^k of the launch offset) and the round-off of δt (ulp(t)/δt): 1e-3 per ratio
        // covers both.
        const int span = e_r > 0.9 ? 40 : 10;
        for (int k = 5; k < 5 + span; ++k) {
          CAPTURE(k);
          CHECK(testing::rel(qs[k + 1] / qs[k], e_r * e_r, 1e-3));
        }
        (void)period;
      }
    }
  }
}

TEST_CASE(
    "closed form: mean incoming impact energy of a CRC rod at high Gamma, flux-weighted random phases") {
  // docs/PHYSICS.md §10.2: with impacts at random plate phases weighted by the relative speed, the mean over
  // impacts of the incoming speed squared is ⟨w²⟩ = (A0ω)² (1 + 3r) / (2 (1 − r)) + O(1/Γ); without the
  // flux weighting it would be (A0ω)² (1 + r) / (2 (1 − r)), a factor (1 + 3r)/(1 + r) = 1.96 lower at
  // r = 0.92. Exact at every Γ, flight by flight: w_{k+1}² = v'_k² + 2g (Z_k − Z_{k+1}).
  const double r = 0.92;
  const double weighted = (1 + 3 * r) / (2 * (1 - r)), unweighted = (1 + r) / (2 * (1 - r));
  for (double gamma : {5.0, 10.0, 20.0, 40.0}) {
    CAPTURE(gamma);
    Params p = scenario::single_rod(Law::Crc, r, gamma, 1.0);
    Engine e(p);
    const double aw = p.a0_m() * p.omega(), g = p.g();
    plate_impacts(e, 2000);  // out of the initial state
    const long k_imp = 1000000;
    const auto imp = plate_impacts(e, k_imp);
    REQUIRE(static_cast<long>(imp.size()) == k_imp);
    std::vector<double> w2(imp.size());
    double sw2 = 0, worst_flight = 0;
    long tc = 0, rested = 0, slow = 0;
    // The plate heights Z come from the impact times in cycles (~1e7 here): their round-off, A0 2π ulp(t),
    // enters 2g ΔZ twice; the rest is round-off of v² (1e-15 relative). 8 times both is the bound.
    const double z_floor = 2 * 2 * g * p.a0_m() * 2 * kPi * 8;
    for (size_t k = 0; k < imp.size(); ++k) {
      const double w = -imp[k].v_above;
      w2[k] = w * w / (aw * aw);
      sw2 += w2[k];
      tc += imp[k].tc_elastic;
      rested += imp[k].rested;
      slow += w < aw;
      if (k + 1 < imp.size() && !imp[k].rested && !imp[k + 1].rested) {
        // The flight from impact k to k + 1: energy conserved (the plate's heights Z from the impact times).
        const double v_out = imp[k].v_below + imp[k].r * (imp[k].v_below - imp[k].v_above);
        const double z_k = p.a0_m() * std::sin(2 * kPi * imp[k].t_cycles);
        const double z_k1 = p.a0_m() * std::sin(2 * kPi * imp[k + 1].t_cycles);
        const double w_next = -imp[k + 1].v_above;
        const double tol = 8e-15 * (w_next * w_next + v_out * v_out) +
                           z_floor * (ulp(imp[k].t_cycles) + ulp(imp[k + 1].t_cycles));
        worst_flight =
            std::max(worst_flight, std::fabs(w_next * w_next - v_out * v_out - 2 * g * (z_k - z_k1)) / tol);
      }
    }
    // Rests are rare here (a landing slow enough to come back within t_c): at most 1e-4 of the impacts, too
    // few to move ⟨w²⟩ (each changes one w² by at most ⟨w²⟩: 1e-4 relative, 1/20 of the statistical error).
    CHECK(rested <= k_imp / 10000);
    CHECK(tc <= k_imp / 10000);
    const double n = static_cast<double>(imp.size());
    const double mean = sw2 / n, err = batch_error(w2), f_slow = static_cast<double>(slow) / n;
    std::printf(
        "closed form, impact energy: Gamma %g: <w^2>/(A0w)^2 = %.4f +- %.4f (flux-weighted %.4f, "
        "unweighted %.4f): ratio %.4f; slow impacts (w < A0w) %.4f; rests %ld; worst flight energy "
        "error / tolerance %.2g\n",
        gamma, mean, err, weighted, unweighted, mean / weighted, f_slow, rested, worst_flight);
    CHECK(worst_flight <= 1);
    // Flux-weighted within 4 statistical errors, the share of slow impacts f_slow (w < A0ω: there the
    // weighting (w + V)_+ is cut off and the phases are not random; each such impact shifts ⟨V²⟩ and ⟨V w⟩
    // by of order (A0ω)²/2, which moves ⟨w²⟩/weighted by of order f_slow, §10.2) and an O(1/Γ) correction
    // 0.5/Γ (the plate's excursion 2A0 against the flight height ~ 12 A0 Γ, 1/(6Γ), times a few impacts of
    // memory); the unweighted value is 1.96x lower, hundreds of standard errors away.
    const double dev = std::fabs(mean / weighted - 1);
    CHECK(dev <= testing::k_sigma(err / weighted, 0) + f_slow + 0.5 / gamma);
    CHECK(std::fabs(mean / unweighted - 1) > 0.5);
  }
}

TEST_CASE(
    "closed form: an elastic rod on a still plate spends time at height x with density 1/(2 sqrt(h (h - "
    "x)))") {
  // docs/PHYSICS.md §10.3: between impacts the rod moves at |v| = sqrt(2g (h − x)), so the time it spends at
  // height x (above its resting place) has density 1/(2 sqrt(h (h − x))) on [0, h], CDF 1 − sqrt(1 − x/h).
  // Samples at iid uniform times over a whole number of bounce periods are iid draws of that law (no sample
  // correlation), so the Kolmogorov–Smirnov distance of n samples exceeds ε with probability at most
  // 2 exp(−2 n ε²) (Dvoretzky–Kiefer–Wolfowitz): ε = sqrt(ln(2/α) / (2n)) at α = 1e-4.
  Params p = scenario::single_rod(Law::Crc, 1.0, 1.0, 1.0);
  p.a0 = 0;  // still plate
  const double g = p.g(), v0 = 1.0, h = v0 * v0 / (2 * g), bounce = 2 * v0 / g;
  Engine e(p);
  e.set_state(0, {0.5 * kD}, {v0});
  const int n = 20000;
  const double span = 2000 * bounce;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, span);
  std::vector<double> times(n);
  for (double& t : times) t = u(rng);
  std::sort(times.begin(), times.end());
  std::vector<double> x(n), z, v;
  for (int k = 0; k < n; ++k) {
    e.advance_to_cycles(times[k] / p.period());
    e.state(z, v);
    x[k] = (z[0] - 0.5 * kD) / h;
  }
  std::sort(x.begin(), x.end());
  auto ks = [&](auto cdf) {
    double d = 0;
    for (int k = 0; k < n; ++k) {
      const double f = cdf(std::clamp(x[k], 0.0, 1.0));
      d = std::max(
          {d, std::fabs(f - static_cast<double>(k) / n), std::fabs(f - static_cast<double>(k + 1) / n)});
    }
    return d;
  };
  const double d_theory = ks([](double s) { return 1 - std::sqrt(1 - s); });
  const double d_uniform = ks([](double s) { return s; });
  const double eps = std::sqrt(std::log(2 / 1e-4) / (2.0 * n));
  std::printf(
      "closed form, height distribution: KS distance %.4f (bound %.4f at alpha 1e-4); against a uniform "
      "density %.4f\n",
      d_theory, eps, d_uniform);
  CHECK(x.back() <= 1 + 1e-9);  // never above h (energy conserved: r = 1, still plate)
  CHECK(d_theory < eps);
  // Resolving power: the same samples reject a uniform height distribution.
  CHECK(d_uniform > 4 * eps);
}
