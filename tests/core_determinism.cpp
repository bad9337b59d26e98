// Same seed => same run, bit for bit; and a determinism hash of a reference run. The hash changes only
// with a deliberate change of the physics or of the event order: update kReferenceHash then, with the
// reason in the commit message.
#include <doctest/doctest.h>

#include <cstring>

#include "core_helpers.hpp"
#include "microbed/scheduler.hpp"

using namespace microbed;

namespace {
std::uint64_t fnv(std::uint64_t h, const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  return h;
}
std::uint64_t run_hash(std::uint64_t seed, Params p = Params{}) {  // default: the paper's default case
  p.seed = seed;
  Engine e(p);
  e.advance_collisions(100000);
  std::vector<double> z, v;
  e.state(z, v);
  std::uint64_t h = 1469598103934665603ULL;
  h = fnv(h, z.data(), z.size() * sizeof(double));
  h = fnv(h, v.data(), v.size() * sizeof(double));
  const double t = e.time_s();
  h = fnv(h, &t, sizeof t);
  const auto& c = e.counters();
  h = fnv(h, &c.pair, sizeof c.pair);
  h = fnv(h, &c.plate, sizeof c.plate);
  return h;
}
}  // namespace

TEST_CASE("same seed, same run, different seed, different run") {
  CHECK(run_hash(1) == run_hash(1));
  CHECK(run_hash(1) != run_hash(2));
}

TEST_CASE("determinism hash of the reference run") {
  // Reference: paper default, seed 1, 1e5 collisions, this machine (x86-64, g++ 12, -O2/-O3 without
  // -ffast-math; the sanitizer build computes the same bits).
  // The hash depends on every rounding on the event path: the fast sincos, Estrin's polynomials, the
  // division-free fifth root of the VDRC law, and the bounds of the plate search, which decide where within
  // ftol each root is found (docs/PERFORMANCE.md lists the choices that change the bits). It is the same for
  // every contact model and for t_c scaled or fixed at 1e-5 s: at 1e-4 g the scaled t_c is 1e-5 s, and in
  // these 1e5 collisions no collision comes within t_c of another, so no contact model acts. Both show at g
  // (below).
  constexpr std::uint64_t kReferenceHash = 8747875766590671658ULL;
  const std::uint64_t h = run_hash(1);
  MESSAGE("determinism hash: " << h);
  CHECK(h == kReferenceHash);
}

TEST_CASE("determinism hash at g (CRC, N = 30, Gamma = 2): the scaled t_c and contact model lasting") {
  // A dense column at g, where the guard acts, so the hash depends on the t_c rule (scaled: 1e-7 s at g) and
  // on the contact model: the merge model with t_c fixed at 1e-5 s, set from the options, must give another
  // run; pure TC gives the same one, as the default never engages here.
  Params p;
  p.n = 30;
  p.law = Law::Crc;
  p.gamma = 2;
  p.g_scale = 1;
  constexpr std::uint64_t kReferenceHashAtG = 6016898545185199468ULL;
  const std::uint64_t h = run_hash(1, p);
  MESSAGE("determinism hash at g: " << h);
  CHECK(h == kReferenceHashAtG);
  Params old = p;
  old.contact = Contact::Merge;
  old.set_tc(1e-5);
  CHECK(run_hash(1, old) != h);
  Params elastic = p;
  elastic.contact = Contact::Elastic;
  CHECK(run_hash(1, elastic) == h);  // the default acts as pure TC here (never engaged)
}

TEST_CASE("scheduler: the top is the minimum, ties go to the lower slot, in both structures") {
  for (const bool linear : {true, false})
    for (const int n : {1, 2, 3, 9, 11, 37, 65, 100, 600, 4100}) {
      CAPTURE(linear);
      CAPTURE(n);
      Scheduler s;
      s.resize(n, linear);
      REQUIRE(s.linear() == linear);
      Rng rng(3);
      std::vector<double> t(n, Scheduler::kNever);
      for (int k = 0; k < 20000; ++k) {
        const int slot = static_cast<int>(rng.next() % n);
        // Few distinct values, so ties are frequent; slot 0 (the base) often re-keyed upward, as the
        // engine's search does.
        const double x = (rng.next() % 4 == 0) ? Scheduler::kNever : static_cast<double>(rng.next() % 50);
        s.set(slot, x);
        t[slot] = x;
        if (k % 3 == 0) continue;  // sets without reads in between, as in one event
        int best = 0;
        for (int i = 1; i < n; ++i)
          if (t[i] < t[best]) best = i;
        double rest = Scheduler::kNever;
        for (int i = 1; i < n; ++i) rest = std::min(rest, t[i]);
        REQUIRE(s.rest_min() == rest);
        REQUIRE(s.top_time() == t[best]);
        if (t[best] != Scheduler::kNever) REQUIRE(s.top() == best);
      }
      // shift keeps the order and moves every finite key.
      s.shift(1.0);
      int best = 0;
      for (int i = 1; i < n; ++i)
        if (t[i] < t[best]) best = i;
      if (t[best] != Scheduler::kNever) {
        CHECK(s.top() == best);
        CHECK(s.top_time() == t[best] - 1.0);
      }
    }
}

TEST_CASE("scheduler: the engine's pattern (re-key the top and its neighbours) over several tree levels") {
  // As a pair event does: the top slot gets a later key or none, its neighbours new keys, then the top
  // is read. Checked against a brute-force minimum; sizes give 1, 2 and 4 levels of the tree.
  for (const bool linear : {true, false})
    for (const int n : {40, 1000, 70000}) {
      if (linear && n > 1000) continue;
      CAPTURE(linear);
      CAPTURE(n);
      Scheduler s;
      s.resize(n, linear);
      Rng rng(11);
      std::vector<double> t(n);
      for (int i = 0; i < n; ++i) {
        t[i] = static_cast<double>(rng.next() % 1000);
        s.set(i, t[i]);
      }
      for (int ev = 0; ev < 3000; ++ev) {
        int best = 0;
        for (int i = 1; i < n; ++i)
          if (t[i] < t[best]) best = i;
        const auto top = s.top_event();
        REQUIRE(top.t == t[best]);
        REQUIRE(top.slot == best);
        const double now = t[best];
        auto rekey = [&](int slot, double x) {
          if (slot < 0 || slot >= n) return;
          t[slot] = x;
          s.set(slot, x);
        };
        // Integer steps keep ties frequent.
        const auto later = [&] {
          return rng.next() % 5 == 0 ? Scheduler::kNever : now + static_cast<double>(rng.next() % 40);
        };
        if (rng.next() % 2) rekey(best, Scheduler::kNever);  // sometimes first, as the lookahead does
        rekey(best - 1, later());
        rekey(best, later());
        rekey(best + 1, later());
        if (rng.next() % 4 == 0) rekey(static_cast<int>(rng.next() % n), later());
      }
    }
}

TEST_CASE("scheduler: a shift that rounds two keys together gives the tie to the lower slot") {
  // 1 and the next double after it differ by 2^-52; shifted by 1024 both round to -1023.
  const double b = 1.0, a = std::nextafter(1.0, 2.0), dt = 1024.0;
  REQUIRE(a - dt == b - dt);
  for (const bool linear : {true, false})
    for (const int n : {10, 100, 5000})
      for (const int gap : {1, 7, 40, 3000}) {
        if (1 + gap >= n) continue;
        CAPTURE(linear);
        CAPTURE(n);
        CAPTURE(gap);
        Scheduler s;
        s.resize(n, linear);
        s.set(1, a);        // later key, lower slot
        s.set(1 + gap, b);  // earlier key, higher slot
        REQUIRE(s.top() == 1 + gap);
        s.shift(dt);
        CHECK(s.top() == 1);
        CHECK(s.top_time() == b - dt);
      }
}
