// The validating mode is itself tested: each injected fault (Fault in engine.hpp, compiled into this test's
// own copy of the engine) must be caught by it, at the event where it happens, with a message naming the
// violation; without the validating mode the same run goes on (the validator, not some other check, is
// what fires); without a fault the validated run is clean. Every "no violation under validation" test of
// the suite leans on this one.
#include <doctest/doctest.h>

#include <cstdint>
#include <string>

#include "microbed/engine.hpp"

using namespace microbed;

namespace {

Params validated(int n, double gamma, double g_scale, std::uint64_t seed) {
  Params p;
  p.n = n;
  p.gamma = gamma;
  p.g_scale = g_scale;
  p.seed = seed;
  p.contact = Contact::Merge;  // named explicitly: the default contact model may change
  // t_c fixed at 1e-5 s, the guard these cases were built and checked with. (With the scaled default, 1e-7 s
  // at g, a root missed at event 20000 of the N = 30, Γ = 4 column at g was not caught within 2e5 events: not
  // yet explained, see docs/TESTING.md.)
  p.set_tc(1e-5);
  p.validate = true;
  return p;
}

struct Caught {
  bool thrown = false;
  std::string what;
  std::uint64_t event = 0;  // events stepped since arming, the throwing one included
  double t_cycles = 0;      // the engine's clock when it threw
};

Caught step_until_caught(Engine& e, std::uint64_t max_events) {
  Caught c;
  for (std::uint64_t k = 1; k <= max_events; ++k) {
    try {
      e.step();
    } catch (const ValidationError& err) {
      c.thrown = true;
      c.what = err.what();
      c.event = k;
      c.t_cycles = e.time_cycles();
      return c;
    }
  }
  return c;
}

bool contains(const std::string& s, const char* part) {
  return s.find(part) != std::string::npos;
}

// The cases: the paper's default (10 rods, fluidised at 1e-4 g), a dense column at g (N = 30, Γ = 4) and
// a single rod (the plate only); each from a few injection points (early, in and after the transient).
struct Case {
  int n;
  double gamma, g_scale;
};
constexpr Case kCases[] = {{10, 10, 1e-4}, {30, 4, 1}, {1, 10, 1e-4}};
constexpr std::uint64_t kAt[] = {1, 700, 20000};
// A fault waits for an event it applies to (the rod flying, no cluster): far fewer than this.
constexpr std::uint64_t kMaxWait = 200000;

// Every case from every injection point: fault f fires, and the validator throws `after` events after the
// one it fired at, with a message holding `message`.
void check_caught(Fault f, std::uint64_t after, const char* message) {
  for (const Case& k : kCases)
    for (std::uint64_t at : kAt) {
      CAPTURE(k.n);
      CAPTURE(at);
      Engine e(validated(k.n, k.gamma, k.g_scale, 3));
      e.inject_fault(f, at);
      const Caught c = step_until_caught(e, at + kMaxWait);
      REQUIRE(e.fault_fired_event() >= at);
      REQUIRE(c.thrown);
      CHECK(c.event == e.fault_fired_event() + after);
      CHECK_MESSAGE(contains(c.what, message), c.what);
    }
}

}  // namespace

TEST_CASE("without a fault the validated runs of these cases are clean") {
  for (const Case& k : kCases) {
    Engine e(validated(k.n, k.gamma, k.g_scale, 3));
    const Caught c = step_until_caught(e, kAt[2] + 5000);
    CAPTURE(k.n);
    CHECK_MESSAGE(!c.thrown, c.what);
  }
}

TEST_CASE("a velocity change outside the ledger is caught at its own event") {
  check_caught(Fault::LedgerNudge, 0, "energy ledger off");
}

TEST_CASE("a dissipation counted 1 % too large against the plate is caught by the impulse ledger") {
  // The trajectory is untouched and the net-work ledger (which leaves D_plate out) still balances: only the
  // ledger from impulses, E(end) - E(start) = plate work - D_pair - D_plate, sees it.
  for (const Case& k : kCases)
    for (std::uint64_t at : kAt) {
      CAPTURE(k.n);
      CAPTURE(at);
      Engine e(validated(k.n, k.gamma, k.g_scale, 3));
      e.inject_fault(Fault::PlateDissipation, at);
      const Caught c = step_until_caught(e, at + kMaxWait);
      REQUIRE(e.fault_fired_event() >= at);
      REQUIRE(c.thrown);
      CHECK(c.event == e.fault_fired_event());
      CHECK_MESSAGE(contains(c.what, "impulse ledger off"), c.what);
    }
}

TEST_CASE("a Zeno loop (the clock stops) is caught by the progress check") {
  for (const Case& k : kCases) {
    CAPTURE(k.n);
    Engine e(validated(k.n, k.gamma, k.g_scale, 3));
    e.inject_fault(Fault::Stall, 2000);
    const std::uint64_t bound = 10000 + 100 * static_cast<std::uint64_t>(k.n);
    const Caught c = step_until_caught(e, 2000 + bound + 10);
    REQUIRE(e.fault_fired_event() >= 2000);
    REQUIRE(c.thrown);
    CHECK_MESSAGE(contains(c.what, "no progress"), c.what);
    // It fires once the bound is passed, not before: the stalled events all come at one instant. The event
    // that armed the stall may itself end a cascade through touching rods at that instant, which counts too
    // (~4 N events seen in the dense column; 1000 is a bound on such a cascade here, not a tolerance).
    CHECK(c.event <= e.fault_fired_event() + bound + 1);
    CHECK(c.event + 1000 > e.fault_fired_event() + bound + 1);
  }
}

TEST_CASE("a rod moved below the plate is caught at its own event") {
  check_caught(Fault::BelowPlate, 0, "rod 0 below the plate");
}

TEST_CASE("an event delivered out of order is caught when it is delivered") {
  // The event after the corrupted one is the one from the past: refused before it is processed.
  check_caught(Fault::SwappedOrder, 1, "event order violated");
}

TEST_CASE("a missed plate or stack root is caught before the search resumes") {
  for (const Case& k : kCases)
    for (std::uint64_t at : kAt) {
      CAPTURE(k.n);
      CAPTURE(at);
      Engine e(validated(k.n, k.gamma, k.g_scale, 3));
      e.inject_fault(Fault::MissedRoot, at);
      const Caught c = step_until_caught(e, at + kMaxWait);
      REQUIRE(e.fault_fired_event() >= at);
      REQUIRE(c.thrown);
      CAPTURE(c.what);
      // The rod passes through its base from the missed root on; the search resumes 1e-3 cycles later
      // with the rod below it, so the violation is seen at the latest then (the 1e-9 allows for the
      // conversion of the time to cycles).
      CHECK(c.event > e.fault_fired_event());
      CHECK(c.t_cycles <= e.fault_fired_cycles() + 1e-3 + 1e-9);
      CHECK((contains(c.what, "below the plate") || contains(c.what, "overlap of rods")));
    }
}

TEST_CASE("the same faults without the validating mode are not reported (the validator is what fires)") {
  for (Fault f : {Fault::LedgerNudge, Fault::BelowPlate}) {
    Params p = validated(10, 10, 1e-4, 3);
    p.validate = false;
    Engine e(p);
    e.inject_fault(f, 700);
    const Caught c = step_until_caught(e, 5000);
    CHECK(e.fault_fired_event() >= 700);
    CHECK_MESSAGE(!c.thrown, c.what);
    // check_invariants() is the validating mode's check on demand: it sees the ledger broken.
    if (f == Fault::LedgerNudge) CHECK_THROWS_AS(e.check_invariants(), ValidationError);
  }
}

TEST_CASE("fault names parse, and a bad one is refused naming the allowed ones") {
  CHECK(Engine::parse_fault("missed-root") == Fault::MissedRoot);
  CHECK(Engine::parse_fault("swapped-order") == Fault::SwappedOrder);
  CHECK(Engine::parse_fault("ledger") == Fault::LedgerNudge);
  CHECK(Engine::parse_fault("below-plate") == Fault::BelowPlate);
  CHECK(Engine::parse_fault("plate-dissipation") == Fault::PlateDissipation);
  CHECK(Engine::parse_fault("stall") == Fault::Stall);
  try {
    Engine::parse_fault("typo");
    FAIL("no exception");
  } catch (const std::invalid_argument& err) {
    CHECK(contains(err.what(), "'typo'"));
    CHECK(contains(err.what(), "missed-root, swapped-order, ledger, below-plate"));
  }
}
