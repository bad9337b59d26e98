// The TC guard's rule, checked against hand-made collisions and against an independent replay of the rule
// over a dense run: pure TC (contact model elastic) flags a collision when either rod collided less than
// t_c before; contact model merge lets an impact pass through touching rods at one instant (a rod's first
// two collisions at that instant are ordinary) and makes the third and later ones elastic.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "microbed/engine.hpp"

using namespace microbed;

namespace {
struct Recorder : CollisionObserver {
  std::vector<Collision> c;
  void on_collision(const Collision& x) override { c.push_back(x); }
};
}  // namespace

TEST_CASE(
    "TC guard, merge: an impact through three touching rods, the middle rod's third collision is elastic") {
  // Rods 0, 1, 2 touching, high above the plate; rod 0 moves up at v, the others rest (relative to free
  // fall). CRC r = 1/2. At t = 0: (0,1) collides (both rods' first), then (1,2) (rod 1's second: still
  // ordinary, the impact passes on), then rod 0, left at v(1-r)/2 = v/4, catches rod 1, left at
  // v(1+r)(1-r)/4 = 3v/16: rod 0's second (ordinary by itself) but rod 1's third at this instant: elastic.
  Params p;
  p.n = 3;
  p.law = Law::Crc;
  p.r_c = 0.5;
  p.g_scale = 1e-4;
  p.contact = Contact::Merge;
  p.set_tc(1e-5);
  Engine e(p);
  const double d = kD, v = 0.01;
  // Touching exactly: each gap z_{k+1} - z_k - d computed in doubles is <= 0 (at most an ulp of overlap,
  // within set_state's allowance), so every collision of the cascade is at exactly t = 0.
  std::vector<double> z{0.5};
  for (int k = 1; k < 3; ++k) {
    double zk = z.back() + d;
    while (zk - z.back() - d > 0) zk = std::nextafter(zk, 0.0);
    z.push_back(zk);
  }
  e.set_state(0.0, z, {v, 0, 0});
  Recorder rec;
  e.set_observer(&rec);
  for (int k = 0; k < 20 && rec.c.size() < 3; ++k) e.step();
  REQUIRE(rec.c.size() >= 3);
  for (int k = 0; k < 3; ++k) {
    CAPTURE(k);
    CHECK(rec.c[k].kind == EventKind::Pair);
    CHECK(rec.c[k].t_cycles == 0);
  }
  CHECK(rec.c[0].i == 0);
  CHECK_FALSE(rec.c[0].tc_elastic);
  CHECK(rec.c[0].r == 0.5);
  CHECK(rec.c[1].i == 1);
  CHECK_FALSE(rec.c[1].tc_elastic);
  CHECK(rec.c[1].r == 0.5);
  CHECK(rec.c[2].i == 0);
  CHECK(rec.c[2].tc_elastic);
  CHECK(rec.c[2].r == 1.0);
  // The closing speed of the third: v/4 - 3v/16 = v/16 (round-off of three collisions: 1e-15 of v).
  CHECK(std::fabs(rec.c[2].v_rel - v / 16) < 1e-15 * v);
}

TEST_CASE(
    "TC guard, elastic: a replay of the rule over a dense run flags exactly the collisions the engine does") {
  // N = 30, Γ = 2, 1e-4 g (lasting contacts do occur) with a long t_c (1e-3 s) so hundreds are flagged.
  // The replay keeps each rod's last collision time from the collision records alone; with the pure TC
  // rule nothing else matters. Times come as cycles (t·f): a comparison within 1e-9 t_c of the threshold
  // could round either way, and is skipped (none is expected).
  Params p;
  p.n = 30;
  p.gamma = 2;
  p.g_scale = 1e-4;
  p.contact = Contact::Elastic;
  p.set_tc(1e-3);
  Engine e(p);
  Recorder rec;
  e.set_observer(&rec);
  e.advance_collisions(20000);
  std::vector<double> last(p.n, -std::numeric_limits<double>::infinity());
  const double period = p.period();
  int flagged = 0, mismatches = 0, ambiguous = 0;
  for (const Collision& c : rec.c) {
    const double t = c.t_cycles * period;
    int a = c.i, b = -1;  // the two rods (b = -1: the plate)
    if (c.kind == EventKind::Pair) b = c.i + 1;
    if (c.kind == EventKind::Stack) b = c.i - 1;
    bool near = false, want = false;
    for (int q : {a, b}) {
      if (q < 0) continue;
      const double dt = t - last[static_cast<std::size_t>(q)];
      if (std::fabs(dt - p.tc_s()) < 1e-9 * p.tc_s()) near = true;
      if (dt < p.tc_s()) want = true;
    }
    if (near)
      ++ambiguous;
    else if (want != c.tc_elastic)
      ++mismatches;
    flagged += c.tc_elastic;
    for (int q : {a, b})
      if (q >= 0) last[static_cast<std::size_t>(q)] = t;
  }
  MESSAGE(rec.c.size() << " collisions, " << flagged << " flagged, " << ambiguous << " at the threshold");
  CHECK(rec.c.size() >= 20000);
  CHECK(flagged > 50);  // the replay is tested on flagged collisions too
  CHECK(mismatches == 0);
  CHECK(ambiguous == 0);
}
