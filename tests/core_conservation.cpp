// Conservation and the energy ledger (docs/PHYSICS.md §3, §7, §9).
#include <doctest/doctest.h>

#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "core_helpers.hpp"
#include "microbed/run.hpp"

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

// The ledger from impulses (docs/PHYSICS.md §7): the plate's work accumulated as J·V at every impact (every
// rod of a resting or lasting body) and the contact force's work on resting rods, independent of every
// dissipation formula. It balances E(end) - E(start) + D_pair + D_plate to round-off on every path: free
// flight (every law, g and 1e-4 g), dense columns whose rods rest on the plate and on the resting stack
// (pure TC, CRC at Gamma = 1.5), and contact model merge (clusters merging and landing as one body).
// Tolerance: round-off, 1e-10 of the ledger's scale (the terms are sums of ~1e5 doubles of either sign;
// the worst seen is ~1e-13). Resolving power: the same ledger with D_plate taken 1 % too large must fail.
namespace {
struct LedgerCase {
  std::string name;
  Params p;
  std::uint64_t collisions;
};
std::vector<LedgerCase> ledger_cases() {
  std::vector<LedgerCase> v;
  for (Law law : kAllLaws)
    for (double gs : {1.0, 1e-4}) {
      Params p;
      p.law = law;
      p.g_scale = gs;
      p.n = 10;
      testing::law_data(p);  // the PDF of law random, the rows of law table
      v.push_back({std::string(law_name(law)), p, 100000});
    }
  Params dense;  // resting landings and bounces on the resting stack
  dense.n = 30;
  dense.law = Law::Crc;
  dense.gamma = 1.5;
  dense.g_scale = 1;
  dense.contact = Contact::Elastic;
  v.push_back({"dense CRC, resting stack", dense, 200000});
  Params merge = dense;  // clusters: merges, bodies landing and resting as one
  merge.contact = Contact::Merge;
  merge.set_tc(1e-5);
  v.push_back({"dense CRC, contact model merge", merge, 200000});
  return v;
}
}  // namespace

TEST_CASE("energy ledger from impulses: E(end) - E(start) = plate work - D_pair - D_plate on every path") {
  for (const LedgerCase& k : ledger_cases()) {
    CAPTURE(k.name);
    CAPTURE(k.p.g_scale);
    Engine e(k.p);
    e.advance_collisions(20000);
    e.reset_counters();
    const double e0 = e.energy();
    e.advance_collisions(k.collisions);
    const auto& c = e.counters();
    const double lhs = e.energy() - e0;
    const double w = e.plate_work();
    const double scale = std::fabs(w) + c.d_pair + c.d_plate + std::fabs(e0) + std::fabs(e.energy());
    REQUIRE(c.d_plate > 0);
    const double residual = lhs - (w - c.d_pair - c.d_plate);
    MESSAGE(k.name << ": relative residual " << std::fabs(residual) / scale << ", rests " << c.resting
                   << ", merges " << c.sticky << ", stack " << c.stack);
    CHECK(std::fabs(residual) / scale < 1e-10);
    CHECK(std::fabs(e.ledger_residual() - residual) <= 1e-13 * scale);  // the same sums, another order
    // Resolving power: D_plate 1 % too large.
    CHECK(std::fabs(lhs - (w - c.d_pair - 1.01 * c.d_plate)) / scale > 1e3 * 1e-10);
    if (k.name.find("resting") != std::string::npos) CHECK(c.resting > 0);
    if (k.name.find("resting") != std::string::npos) CHECK(c.stack > 0);
    if (k.name.find("merge") != std::string::npos) CHECK(c.sticky > 0);
  }
}

TEST_CASE("run --json: plate_work over the duration is power_in, ledger_residual is round-off") {
  Params p;  // the paper's default, short
  p.warmup = 3000;
  p.cycles = 300;
  const RunResult r = run_protocol(p);
  const double t = p.cycles * p.period();
  CHECK(testing::rel(r.plate_work / t, r.power_in, 1e-15));
  CHECK(r.plate_work > 0);
  // Round-off of sums of ~1e4 terms of the size of E.
  CHECK(std::fabs(r.ledger_residual) < 1e-12 * (r.plate_work + std::fabs(r.mean_energy)));
  const auto j = r.to_json();
  CHECK(j.at("plate_work").get<double>() == r.plate_work);
  CHECK(j.at("ledger_residual").get<double>() == r.ledger_residual);
  // In a steady state the input balances the dissipation within the drift of E (P_diss from the dissipation
  // counters, plate_work from the impulses: two different accumulations).
  CHECK(std::fabs(r.power_in - r.power_diss) * t < 10 * r.mean_energy);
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
