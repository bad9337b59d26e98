// Numerical edge cases: each case either works, with an assertion that could fail,
// or is refused by Params::validate_all() with a reason. Engine API only.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "core_helpers.hpp"
#include "microbed/engine.hpp"

using namespace microbed;

namespace {

Params column(int n, Law law, double r, double gamma, double g_scale) {
  Params p = testing::column_params(law, n, gamma, g_scale);
  p.r_c = r;
  p.set_tc(1e-5 / std::sqrt(g_scale));  // scaled like the time unit sqrt(d/g)
  p.validate = true;
  return p;
}

// The exact plate position at time t (cycles), from the fractional part only.
double plate_exact(const Params& p, double t_cycles) {
  const double frac = t_cycles - std::floor(t_cycles);
  return p.a0_m() * std::sin(2 * kPi * frac);
}

bool refused_with(const Params& p, const std::string& word) {
  for (const auto& e : p.validate_all())
    if (e.find(word) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("edge: Gamma just below 1: a column comes to rest on the plate and is never released") {
  for (int n : {1, 10}) {
    CAPTURE(n);
    Params p = column(n, Law::Crc, 0.5, 0.99, 1.0);
    Engine e(p);
    e.advance_to_cycles(300);
    CHECK(e.n_resting() == n);
    const auto rel = e.counters().releases;
    e.advance_to_cycles(400);
    CHECK(e.counters().releases == rel);  // sin ωt = 1/Γ > 1 has no solution
    CHECK(e.n_resting() == n);
    std::vector<double> z, v;
    e.state(z, v);
    // Explicit scales (the plate's amplitude A0 and speed A0ω, both below 1): 1e-12 of them is round-off.
    CHECK(std::fabs(z[0] - 0.5 * kD - e.plate_z()) < 1e-12 * p.a0_m());
    CHECK(std::fabs(v[0] - e.plate_v()) < 1e-12 * p.a0_m() * p.omega());
    e.check_invariants();
  }
}

TEST_CASE("edge: Gamma just above 1: a resting column is released every cycle and stays valid") {
  for (int n : {1, 10}) {
    CAPTURE(n);
    Params p = column(n, Law::Crc, 0.0, 1.01, 1.0);
    Engine e(p);
    e.advance_to_cycles(200);
    const auto rel = e.counters().releases;
    e.advance_to_cycles(300);
    CHECK(e.counters().releases - rel >= 90);  // about one release per cycle
    e.check_invariants();
    CHECK(e.worst_ledger_error() < 1e-9);
  }
}

TEST_CASE("edge: Gamma = 1e4 (and the 1e6 limit) under validation") {
  Params p = column(10, Law::Vdrc, 0.92, 1e4, 1.0);
  REQUIRE(p.validate_all().empty());
  Engine e(p);
  e.advance_collisions(20000);
  e.check_invariants();
  CHECK(std::isfinite(e.energy()));
  CHECK(e.worst_ledger_error() < 1e-9);
  Params q = p;
  q.gamma = 2e6;
  CHECK(refused_with(q, "--gamma"));
}

TEST_CASE("edge: g_scale = 1e-8 under validation, g_scale 0 is refused with a reason") {
  Params p = column(10, Law::Vdrc, 0.92, 10, 1e-8);
  REQUIRE(p.validate_all().empty());
  Engine e(p);
  e.advance_collisions(20000);
  e.check_invariants();
  CHECK(e.counters().collisions >= 20000);
  CHECK(e.worst_ledger_error() < 1e-9);
  Params q = p;
  q.g_scale = 0;
  CHECK(refused_with(q, "--g-scale"));
  q.g_scale = -1e-8;
  CHECK(refused_with(q, "--g-scale"));
}

TEST_CASE("edge: N = 1 for every law") {
  for (Law law : kAllLaws) {
    CAPTURE(law_name(law));
    Params p = column(1, law, 0.92, 5, 1.0);
    testing::law_data(p);
    Engine e(p);
    e.advance_collisions(5000);
    e.check_invariants();
    CHECK(e.counters().pair == 0);
    CHECK(e.counters().plate + e.counters().stack == e.counters().collisions);
  }
  Params q = column(0, Law::Crc, 0.92, 5, 1.0);
  CHECK(refused_with(q, "--n"));
}

TEST_CASE("edge: r = 1 (CRC) on a moving plate, pure TC model: nothing is dissipated") {
  Params p = column(10, Law::Crc, 1.0, 5, 1.0);
  p.contact = Contact::Elastic;
  Engine e(p);
  e.advance_collisions(50000);
  e.check_invariants();
  CHECK(e.counters().d_pair == 0.0);
  CHECK(e.counters().d_plate == 0.0);
  // The ledger is then E(end) - E(start) = W_plate,net.
  CHECK(e.worst_ledger_error() < 1e-9);
}

TEST_CASE("edge: r = 0 (CRC), N = 10: completely inelastic column stays valid") {
  Params p = column(10, Law::Crc, 0.0, 5, 1.0);
  Engine e(p);
  e.advance_to_cycles(100);
  e.check_invariants();
  CHECK(e.counters().collisions > 0);
  CHECK(e.counters().d_pair + e.counters().d_plate > 0);
  Params q = p;
  q.r_c = -0.01;
  CHECK(refused_with(q, "--r"));
  q.r_c = 1.01;
  CHECK(refused_with(q, "--r"));
}

// Regression (found by the hardening work): advance_to_cycles() across a long interval without events
// (a rod resting on the plate at Γ < 1, which never releases) used to leave the clock ~1e8 periods after
// the epoch, so sin(ωt) was evaluated at ωt ~ 6e8 rad (plate off by ~5e-10 m). Fixed: the epoch moves by
// whole cycles before the jump.
TEST_CASE("edge: phase precision after 1e8 cycles: a resting rod at Gamma < 1 rides the exact plate") {
  Params p = column(1, Law::Crc, 0.0, 0.5, 1.0);
  Engine e(p);
  e.advance_to_cycles(50);
  REQUIRE(e.n_resting() == 1);
  for (double t : {1e8 + 0.125, 1e8 + 0.25, 1e8 + 0.5, 1e8 + 0.75}) {
    CAPTURE(t);
    e.advance_to_cycles(t);
    CHECK(e.time_cycles() == doctest::Approx(t).epsilon(1e-15));
    CHECK(std::fabs(e.plate_z() - plate_exact(p, t)) < 1e-12 * p.a0_m());
    std::vector<double> z, v;
    e.state(z, v);
    CHECK(std::fabs(z[0] - 0.5 * kD - plate_exact(p, t)) < 1e-12 * p.a0_m());
  }
  e.check_invariants();
}

TEST_CASE(
    "edge: phase precision after 1e8 cycles: a bouncing rod's orbit is the same at t = 1e8 as at t = 0") {
  // A single CRC rod (r = 0.92, Γ = 0.5, inside the period-1 window) started at the same phase and the
  // same height above the plate, once at t = 0.125 and once at t = 1e8 + 0.125 cycles. The dynamics depend
  // on the phase only, so the two runs must agree to round-off.
  Params p = column(1, Law::Crc, 0.92, 0.5, 1.0);
  p.set_tc(0);
  Engine a(p), b(p);
  const double t0 = 0.125, big = 1e8;  // both exactly representable: the same phase
  const double zp = plate_exact(p, t0);
  a.set_state(t0, {zp + 0.5 * kD + 0.3 * kD}, {0.0});
  b.set_state(big + t0, {zp + 0.5 * kD + 0.3 * kD}, {0.0});
  CHECK(std::fabs(b.plate_z() - a.plate_z()) < 1e-12 * p.a0_m());
  a.advance_to_cycles(t0 + 100);
  b.advance_to_cycles(big + t0 + 100);
  CHECK(a.counters().collisions == b.counters().collisions);
  std::vector<double> za, va, zb, vb;
  a.state(za, va);
  b.state(zb, vb);
  CHECK(std::fabs(za[0] - zb[0]) < 1e-9 * kD);
  CHECK(std::fabs(va[0] - vb[0]) < 1e-9 * std::fabs(va[0]) + 1e-12);
  b.check_invariants();
}
