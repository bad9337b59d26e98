// Single-rod checks with known answers (docs/PHYSICS.md §9): the period-1 orbit of a CRC rod and its
// stability window, and the completely inelastic rod's take-off and period-1 locking.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core_helpers.hpp"

using namespace microbed;

namespace {
struct Impact {
  double t_cycles, phase, v_after;
};
// Run a single rod until `count` plate impacts have been seen after `skip` impacts.
std::vector<Impact> impacts(Params p, int skip, int count, bool launch = false) {
  p.set_tc(0);  // no guard: impacts here are a period apart
  Engine e(p);
  if (launch) {
    // Start near the period-1 orbit: leave the plate at the orbit's phase with 1% more than its speed.
    const double c = kPi * (1 - p.r_c) / ((1 + p.r_c) * p.gamma);
    const double phase = std::acos(std::min(1.0, c));
    const double z0 = p.a0_m() * std::sin(phase) + 0.5 * kD + 1e-9;
    e.set_state(phase / (2 * kPi), {z0}, {1.01 * kPi * p.g() / p.omega()});
  }
  std::vector<Impact> out;
  std::vector<double> z, v;
  int seen = 0;
  for (long guard = 0; guard < 50'000'000 && static_cast<int>(out.size()) < count; ++guard) {
    const EventKind k = e.step();
    if (k == EventKind::None) break;
    if (k != EventKind::Plate) continue;
    if (++seen <= skip) continue;
    e.state(z, v);
    out.push_back({e.time_cycles(), e.plate_phase(), v[0]});
  }
  return out;
}
}  // namespace

TEST_CASE("CRC rod: period-1 orbit phase and post-impact speed") {
  const double e_r = 0.92;
  for (double gamma : {0.3, 0.6, 0.9}) {
    CAPTURE(gamma);
    Params p = scenario::single_rod(Law::Crc, e_r, gamma, 1.0);
    const auto imp = impacts(p, 3000, 20, true);
    REQUIRE(imp.size() == 20);
    const double cos_expected = kPi * (1 - e_r) / ((1 + e_r) * gamma);
    const double v_expected = kPi * p.g() / p.omega();
    for (const auto& x : imp) {
      CHECK(std::cos(x.phase) == doctest::Approx(cos_expected).epsilon(1e-6));
      CHECK(x.v_after == doctest::Approx(v_expected).epsilon(1e-6));
    }
    // One impact per cycle.
    CHECK(imp.back().t_cycles - imp.front().t_cycles == doctest::Approx(19).epsilon(1e-9));
  }
}

TEST_CASE("CRC rod: the period-1 window's edges") {
  const double e_r = 0.92;
  const double g1 = kPi * (1 - e_r) / (1 + e_r);
  const double g2 = std::sqrt(g1 * g1 + 4 * std::pow(1 + e_r * e_r, 2) / std::pow(1 + e_r, 4));
  // (Γ1 = 0.1309, Γ2 = 1.0103 for e = 0.92: the engine's orbits are checked against them below.)
  auto spread = [&](double gamma) {
    Params p = scenario::single_rod(Law::Crc, e_r, gamma, 1.0);
    const auto imp = impacts(p, 4000, 40, true);
    double lo = 1e9, hi = -1e9;
    for (const auto& x : imp) {
      lo = std::min(lo, x.v_after);
      hi = std::max(hi, x.v_after);
    }
    return imp.size() < 40 ? -1.0 : (hi - lo) / (kPi * p.g() / p.omega());
  };
  // Just inside: locked (no spread of the post-impact speed); just above Γ2: period doubling.
  CHECK(spread(g2 - 0.03) < 1e-6);
  CHECK(spread(g2 + 0.03) > 1e-3);
  // Just above Γ1 the orbit exists and is stable; below it the rod cannot keep up and comes to rest.
  CHECK(spread(g1 + 0.03) < 1e-6);
  Params below = scenario::single_rod(Law::Crc, e_r, g1 - 0.02, 1.0);
  below.set_tc(1e-5);
  Engine e(below);
  for (int k = 0; k < 2'000'000 && e.n_resting() == 0; ++k)
    if (e.step() == EventKind::None) break;
  CHECK(e.n_resting() == 1);
}

TEST_CASE("Completely inelastic rod: take-off at sin(wt) = 1/Gamma") {
  for (double gamma : {1.5, 2.0, 3.0}) {
    CAPTURE(gamma);
    Params p = scenario::single_rod(Law::Crc, 0.0, gamma, 1.0);
    Engine e(p);
    int releases = 0;
    for (int k = 0; k < 200000 && releases < 30; ++k) {
      const EventKind kind = e.step();
      if (kind == EventKind::Release) {
        ++releases;
        CHECK(e.plate_phase() == doctest::Approx(std::asin(1 / gamma)).epsilon(1e-9));
        CHECK(std::cos(e.plate_phase()) > 0);  // rising phase
      }
    }
    CHECK(releases == 30);
  }
}

TEST_CASE("Completely inelastic rod: period-1 locking for 3.297 < Gamma < 3.724") {
  for (double gamma : {3.4, 3.6}) {
    CAPTURE(gamma);
    Params p = scenario::single_rod(Law::Crc, 0.0, gamma, 1.0);
    const auto imp = impacts(p, 200, 20);
    REQUIRE(imp.size() == 20);
    for (size_t k = 1; k < imp.size(); ++k) {
      CHECK(std::cos(imp[k].phase) == doctest::Approx(kPi / gamma).epsilon(1e-6));
      CHECK(imp[k].t_cycles - imp[k - 1].t_cycles == doctest::Approx(1.0).epsilon(1e-7));
    }
  }
  // Above 3.724 the period doubles: flights are no longer one period each.
  Params p = scenario::single_rod(Law::Crc, 0.0, 3.9, 1.0);
  const auto imp = impacts(p, 200, 20);
  REQUIRE(imp.size() == 20);
  double worst = 0;
  for (size_t k = 1; k < imp.size(); ++k)
    worst = std::max(worst, std::fabs(imp[k].t_cycles - imp[k - 1].t_cycles - 1));
  CHECK(worst > 1e-3);
}
