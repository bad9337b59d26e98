// The rod-plate root search: hand-made grazing cases and random cases against a dense scan.
#include <doctest/doctest.h>

#include <cmath>

#include "core_helpers.hpp"

using namespace microbed;

namespace {
Params one_rod(double gamma, double gs) {
  Params p;
  p.n = 1;
  p.law = Law::Crc;
  p.r_c = 0.9;
  p.gamma = gamma;
  p.g_scale = gs;
  p.tc = 0;
  return p;
}
// First plate collision time (s) from a free rod at (z, v) at t = 0, or -1 if none within `horizon_s`.
double first_hit(const Params& p, double z, double v, double horizon_s) {
  Engine e(p);
  e.set_state(0.0, {z}, {v});
  for (int k = 0; k < 10'000'000; ++k) {
    const EventKind kind = e.step();
    if (e.time_s() > horizon_s) return -1;
    if (kind == EventKind::Plate) return e.time_s();
    if (kind == EventKind::None) return -1;
  }
  return -2;
}
double F(const Params& p, double z, double v, double t) {
  return z + v * t - 0.5 * p.g() * t * t - 0.5 * kD - p.a0_m() * std::sin(p.omega() * t);
}
}  // namespace

TEST_CASE("grazing: a trajectory that just touches the plate is found, a near miss is not") {
  const Params p = one_rod(10, 1.0);
  const double w = p.omega(), A = p.a0_m(), g = p.g();
  // Tangency at phase φ* where the plate accelerates downward faster than g (F'' > 0 there):
  // the rod's parabola touches the plate's curve from above at t*.
  for (double phase : {1.0, 1.3, 1.6, 2.0}) {
    CAPTURE(phase);
    const double ts = phase / w;
    const double zp = A * std::sin(w * ts) + 0.5 * kD, vp = A * w * std::cos(w * ts);
    for (double depth : {1e-9, 1e-7}) {
      CAPTURE(depth);
      // Rod state at t = 0 such that at t* it is at zp - depth with the plate's velocity.
      const double z_hit = zp - depth;
      const double v0 = vp + g * ts;
      const double z0 = z_hit - v0 * ts + 0.5 * g * ts * ts;
      if (F(p, z0, v0, 0) <= 0) continue;
      const double t_hit = first_hit(p, z0, v0, 2 * ts);
      CHECK(t_hit > 0);
      CHECK(t_hit <= ts);
      CHECK(std::fabs(F(p, z0, v0, t_hit)) < 1e-12);
      // The same trajectory lifted by 2·depth misses.
      const double T = 2 * kPi / w;
      const double t_miss = first_hit(p, z0 + 2 * depth, v0, ts + 0.1 * T);
      CHECK(!(t_miss > ts - 0.02 * T && t_miss < ts + 0.02 * T));
    }
  }
}

TEST_CASE("random cases: the search finds the first root a dense scan finds") {
  Rng rng(12345);
  int checked = 0;
  for (double gamma : {0.5, 3.0, 10.0, 50.0}) {
    for (double gs : {1.0, 1e-4}) {
      const Params p = one_rod(gamma, gs);
      const double T = p.period(), A = p.a0_m(), aw = A * p.omega();
      for (int c = 0; c < 25; ++c) {
        const double z = 0.5 * kD + A + (0.05 + 3 * rng.uniform()) * A * std::max(1.0, gamma / 5);
        const double v = (2 * rng.uniform() - 1) * 3 * aw;
        // Dense scan over 4 cycles, then bisection at the first sign change.
        const int steps = 400000;
        const double dt = 4 * T / steps;
        double t_scan = -1;
        for (int k = 1; k <= steps; ++k) {
          if (F(p, z, v, k * dt) <= 0) {
            double lo = (k - 1) * dt, hi = k * dt;
            for (int it = 0; it < 200; ++it) {
              const double mid = 0.5 * (lo + hi);
              (F(p, z, v, mid) > 0 ? lo : hi) = mid;
            }
            t_scan = hi;
            break;
          }
        }
        if (t_scan < 0) continue;
        const double t_found = first_hit(p, z, v, 5 * T);
        CAPTURE(gamma);
        CAPTURE(gs);
        CAPTURE(z);
        CAPTURE(v);
        REQUIRE(t_found > 0);
        // Never later than the scan's root (a graze between scan points may make it earlier, then it
        // must be a real touching point).
        CHECK(t_found <= t_scan + 1e-9 * T);
        if (t_found < t_scan - 1e-9 * T) CHECK(std::fabs(F(p, z, v, t_found)) < 1e-12);
        else CHECK(t_found == doctest::Approx(t_scan).epsilon(1e-9));
        ++checked;
      }
    }
  }
  CHECK(checked > 100);
}
