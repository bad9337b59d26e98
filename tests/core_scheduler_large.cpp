// Long columns: the tree scheduler over several levels and the lookahead of do_pair, in the engine.
#include <doctest/doctest.h>

#include <vector>

#include "microbed/engine.hpp"

using namespace microbed;

namespace {
Params long_column(int n) {
  Params p = scenario::paper_default();
  p.n = n;
  p.gamma = 50;
  return p;
}
}  // namespace

TEST_CASE("long column: the lookahead changes no bit of a run, and it is used") {
  // 7e4 rods: 7e4 slots, over the lookahead's threshold (2^16), four levels of the tree.
  const Params p = long_column(70000);
  Engine a(p), b(p);
  b.set_lookahead(false);
  constexpr std::uint64_t kCollisions = 1'500'000;
  a.advance_collisions(kCollisions);
  b.advance_collisions(kCollisions);
  MESSAGE("lookahead events: " << a.counters().lookahead << " of " << kCollisions);
  CHECK(a.counters().lookahead > kCollisions / 10);
  CHECK(b.counters().lookahead == 0);
  CHECK(a.time_cycles() == b.time_cycles());
  CHECK(a.counters().pair == b.counters().pair);
  CHECK(a.counters().tc_elastic == b.counters().tc_elastic);
  CHECK(a.counters().sticky == b.counters().sticky);
  std::vector<double> za, va, zb, vb;
  a.state(za, va);
  b.state(zb, vb);
  CHECK(za == zb);
  CHECK(va == vb);
}

TEST_CASE("long column: the validating mode finds no overlap, missed collision or ledger error") {
  // Every event checked (O(N) each): a short stretch of a 7e4-rod column with the lookahead on.
  Params p = long_column(70000);
  p.validate = true;
  Engine e(p);
  e.set_validate(false);
  e.advance_collisions(300'000);  // into the falling, colliding column first
  e.set_validate(true);
  const auto ahead_before = e.counters().lookahead;
  CHECK_NOTHROW(e.advance_collisions(3000));
  MESSAGE("lookahead events while validating: " << e.counters().lookahead - ahead_before << " of 3000");
  CHECK(e.counters().lookahead > ahead_before);
  CHECK(e.worst_ledger_error() < 1e-9);
}
