// Conservation and the energy ledger (docs/PHYSICS.md §3, §7, §9).
#include <doctest/doctest.h>

#include <cmath>
#include <numeric>

#include "core_helpers.hpp"

using namespace microbed;

TEST_CASE("r = 1 and a still plate: energy conserved to round-off over 1e6 collisions") {
  Params p;
  p.n = 10;
  p.law = Law::Crc;
  p.r_c = 1.0;
  p.a0 = 0;  // still plate
  p.g_scale = 1;
  p.set_tc(0);
  p.contact = Contact::Elastic;
  Engine e(p);
  const double e0 = e.energy();
  REQUIRE(e0 > 0);
  e.advance_collisions(1'000'000);
  CHECK(e.counters().collisions == 1'000'000);
  CHECK(e.counters().d_pair == 0.0);
  CHECK(e.counters().d_plate == 0.0);
  CHECK(std::fabs(e.energy() - e0) / e0 < 1e-9);
  CHECK_NOTHROW(e.check_invariants());
}

TEST_CASE("energy ledger E(end) - E(start) = W_plate,net - D_rod-rod for every law") {
  for (Law law : kAllLaws) {
    for (double gs : {1.0, 1e-4}) {
      CAPTURE(law_name(law));
      CAPTURE(gs);
      Params p;
      p.law = law;
      p.g_scale = gs;
      p.n = 10;
      testing::law_data(p);
      Engine e(p);
      e.advance_collisions(20000);
      e.reset_counters();
      const double e0 = e.energy();
      e.advance_collisions(100000);
      const auto& c = e.counters();
      const double lhs = e.energy() - e0;
      const double rhs = e.plate_work_net() - c.d_pair;
      const double scale = std::fabs(e.plate_work_net()) + c.d_pair + c.d_plate + std::fabs(e0);
      CHECK(c.d_pair + c.d_plate > 0);
      CHECK(std::fabs(lhs - rhs) / scale < 1e-10);
    }
  }
}

TEST_CASE("rod-rod collisions conserve momentum") {
  // Between events the total momentum changes only by gravity, -N g dt; a rod-rod collision adds nothing.
  Params p;
  p.g_scale = 1;
  p.n = 10;
  p.law = Law::Vdrc;
  Engine e(p);
  e.advance_collisions(5000);
  std::vector<double> z, v;
  int pairs = 0;
  for (int k = 0; k < 200000 && pairs < 20000; ++k) {
    e.state(z, v);
    const double p0 = std::accumulate(v.begin(), v.end(), 0.0);
    const double t0 = e.time_s();
    const bool free_before = e.n_resting() == 0;  // resting rods move with the plate, not with -g
    const EventKind kind = e.step();
    if (kind != EventKind::Pair || !free_before || e.n_resting() != 0) continue;
    ++pairs;
    e.state(z, v);
    const double p1 = std::accumulate(v.begin(), v.end(), 0.0);
    const double expected = p0 - p.n * p.g() * (e.time_s() - t0);
    double vmax = 0;
    for (double x : v) vmax = std::max(vmax, std::fabs(x));
    REQUIRE(std::fabs(p1 - expected) <= 1e-12 * (vmax * p.n + 1e-30) + 1e-15);
  }
  CHECK(pairs == 20000);
}

// A precondition of set_state, not the validating mode (that one is tested on injected faults in
// tests/fault_injection.cpp).
TEST_CASE("set_state refuses a hand-made overlap") {
  Params p;
  p.n = 3;
  Engine e(p);
  CHECK_THROWS_AS(e.set_state(0.0, {0.005, 0.012, 0.03}, {0, 0, 0}), std::invalid_argument);
}
