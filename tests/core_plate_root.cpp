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
  p.set_tc(0);
  return p;
}
// First plate collision time (s) from a free rod at (z, v) at time t0 (s), or -1 if none up to `horizon_s`.
double first_hit_from(const Params& p, double t0, double z, double v, double horizon_s) {
  Engine e(p);
  e.set_state(t0 / p.period(), {z}, {v});
  for (int k = 0; k < 10'000'000; ++k) {
    const EventKind kind = e.step();
    if (e.time_s() > horizon_s) return -1;
    if (kind == EventKind::Plate) return e.time_s();
    if (kind == EventKind::None) return -1;
  }
  return -2;
}
double first_hit(const Params& p, double z, double v, double horizon_s) {
  return first_hit_from(p, 0.0, z, v, horizon_s);
}
// The gap at time t of a rod that was free at (z, v) at time t0.
double F_from(const Params& p, double t0, double z, double v, double t) {
  const double s = t - t0;
  return z + v * s - 0.5 * p.g() * s * s - 0.5 * kD - p.a0_m() * std::sin(p.omega() * t);
}
double F(const Params& p, double z, double v, double t) {
  return F_from(p, 0.0, z, v, t);
}
// The first root of that gap in (t0, t0 + span] by a dense scan of `steps` points, then bisection at the
// first sign change; -1 when the gap stays positive.
double scan_first_root(const Params& p, double t0, double z, double v, double span, int steps) {
  const double dt = span / steps;
  for (int k = 1; k <= steps; ++k) {
    if (F_from(p, t0, z, v, t0 + k * dt) <= 0) {
      double lo = t0 + (k - 1) * dt, hi = t0 + k * dt;
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (F_from(p, t0, z, v, mid) > 0 ? lo : hi) = mid;
      }
      return hi;
    }
  }
  return -1;
}
// The search's root against the scan's: never later (a graze between scan points may make it earlier, then
// it must be a real touching point, a gap below 1e-12 m), else the same root (Approx, epsilon 1e-9).
void check_against_scan(const Params& p, double t0, double z, double v, double t_found, double t_scan) {
  const double T = p.period();
  REQUIRE(t_found > 0);
  CHECK(t_found <= t_scan + 1e-9 * T);
  if (t_found < t_scan - 1e-9 * T)
    CHECK(std::fabs(F_from(p, t0, z, v, t_found)) < 1e-12);
  else
    CHECK(t_found == doctest::Approx(t_scan).epsilon(1e-9));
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
        // Dense scan over 4 cycles.
        const double t_scan = scan_first_root(p, 0.0, z, v, 4 * T, 400000);
        if (t_scan < 0) continue;
        CAPTURE(gamma);
        CAPTURE(gs);
        CAPTURE(z);
        CAPTURE(v);
        check_against_scan(p, 0.0, z, v, first_hit(p, z, v, 5 * T), t_scan);
        ++checked;
      }
    }
  }
  CHECK(checked > 100);
}

// The rising-plate bound (engine.cpp, top): while the plate rises, the quadratic model is a lower bound up
// to the phase π/2, so the search takes long model steps there. Starts inside the plate's band at random
// phases (most of them rising), against a dense scan; and grazing trajectories that touch the plate while
// it rises, at microgravity, where the model steps are longest.
TEST_CASE("rising plate: starts inside the band at random phases find the first root a dense scan finds") {
  Rng rng(2026);
  int checked = 0, rising = 0;
  for (double gamma : {1.5, 10.0, 50.0}) {
    for (double gs : {1.0, 1e-2, 1e-4}) {
      const Params p = one_rod(gamma, gs);
      const double T = p.period(), A = p.a0_m(), w = p.omega(), aw = A * w;
      for (int c = 0; c < 20; ++c) {
        const double t0 = T * rng.uniform();
        const double zp = A * std::sin(w * t0) + 0.5 * kD;
        const double z =
            zp + (1e-6 + 1.5 * rng.uniform()) * A;  // above the plate, inside its band or just over
        const double v = A * w * std::cos(w * t0) + (2 * rng.uniform() - 1) * 2 * aw;
        if (F_from(p, t0, z, v, t0) <= 0) continue;
        const double t_scan = scan_first_root(p, t0, z, v, 2 * T, 200000);
        if (t_scan < 0) continue;
        CAPTURE(gamma);
        CAPTURE(gs);
        CAPTURE(t0);
        CAPTURE(z);
        CAPTURE(v);
        check_against_scan(p, t0, z, v, first_hit_from(p, t0, z, v, t0 + 3 * T), t_scan);
        ++checked;
        if (std::cos(w * t_scan) > 0) ++rising;
      }
    }
  }
  MESSAGE(checked << " cases, " << rising << " of them hit while the plate rises");
  CHECK(checked > 100);
  CHECK(rising > 40);
}

TEST_CASE(
    "rising plate: a microgravity trajectory that just touches the rising plate is found, a near miss is "
    "not") {
  for (double gs : {1e-4, 1e-2}) {
    const Params p = one_rod(10, gs);
    const double w = p.omega(), A = p.a0_m(), g = p.g(), T = p.period();
    // Tangency needs F'' > 0 at the touch: phases in (0, π/2) while the plate rises.
    for (double phase : {0.05, 0.3, 0.8, 1.2, 1.5}) {
      CAPTURE(gs);
      CAPTURE(phase);
      const double ts = phase / w + 3 * T;  // the touch in the fourth cycle after the start
      const double zp = A * std::sin(w * ts) + 0.5 * kD, vp = A * w * std::cos(w * ts);
      for (double depth : {1e-10, 1e-8}) {
        CAPTURE(depth);
        // Start one third of a cycle before the touch (inside the band), in free flight to it.
        const double t0 = ts - T / 3;
        const double z_hit = zp - depth;
        const double v0 = vp + g * (ts - t0);
        const double z0 = z_hit - v0 * (ts - t0) + 0.5 * g * (ts - t0) * (ts - t0);
        if (F_from(p, t0, z0, v0, t0) <= 0) continue;
        // Is the touch the first root? (The free flight may meet the plate earlier.)
        bool earlier = false;
        for (int k = 1; k < 100000 && !earlier; ++k) {
          const double t = t0 + (ts - t0) * k / 100000.0;
          earlier = t < ts - 1e-6 * T && F_from(p, t0, z0, v0, t) <= 0;
        }
        if (earlier) continue;
        const double t_hit = first_hit_from(p, t0, z0, v0, ts + T);
        CHECK(t_hit > 0);
        CHECK(t_hit <= ts);
        CHECK(std::fabs(F_from(p, t0, z0, v0, t_hit)) < 1e-12);
        const double t_miss = first_hit_from(p, t0, z0 + 2 * depth, v0, ts + 0.1 * T);
        CHECK(!(t_miss > ts - 0.02 * T && t_miss < ts + 0.02 * T));
      }
    }
  }
}
