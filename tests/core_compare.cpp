// The comparison's core: `--compare` parsing and lock-stepped Sessions.
#include <doctest/doctest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>

#include "microbed/compare.hpp"
#include "microbed/session.hpp"

using namespace microbed;

namespace {
// The message of parse_compare's error (empty when it accepts).
std::string refusal(const std::string& list, bool has_pdf = false, bool allow_auto = true) {
  try {
    parse_compare(list, has_pdf, allow_auto);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}
bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

Params live(Law law) {
  Params p;  // the paper's default column at g: many cycles per second of test time
  p.law = law;
  p.g_scale = 1.0;
  p.seed = 11;
  return p;
}
Session* fresh(std::unique_ptr<Session>& s, const Params& p) {
  SessionOptions so;
  so.warm_up = false;
  s = std::make_unique<Session>(p, so);
  s->begin_measurement();
  return s.get();
}
}  // namespace

TEST_CASE("parse_compare: 2-4 distinct laws, in order, every refusal names what is allowed") {
  const auto two = parse_compare("crc,vdrc", false);
  REQUIRE(two.size() == 2);
  CHECK(two[0].law == Law::Crc);
  CHECK(two[1].law == Law::Vdrc);
  CHECK(compare_names(two) == "crc,vdrc");
  CHECK(parse_compare(" vdrc , bizon,mcnamara-falcon,crc", false).size() == 4);
  const auto aut = parse_compare("crc,vdrc,random:auto", false);
  CHECK(aut[2].random_auto);
  CHECK(aut[2].law == Law::Random);
  CHECK(parse_compare("crc,random", true).size() == 2);  // random with a PDF

  const std::string one = refusal("crc");
  CHECK(has(one, "1 law"));
  CHECK(has(one, "2 to 4"));
  CHECK(has(one, "mcnamara-falcon"));
  CHECK(has(refusal("crc,vdrc,bizon,mcnamara-falcon,random", true), "5 laws"));
  const std::string unknown = refusal("crc,vdcr");
  CHECK(has(unknown, "unknown law 'vdcr'"));
  CHECK(has(unknown, "allowed: crc, vdrc, bizon, mcnamara-falcon, random, table, random:auto"));
  CHECK(has(refusal("crc,crc"), "law 'crc' twice"));
  CHECK(has(refusal("crc,,vdrc"), "empty entry"));
  CHECK(has(refusal("crc,random"), "--r-pdf"));
  CHECK(has(refusal("crc,random:auto"), "put vdrc in the list"));
  CHECK(has(refusal("vdrc,random:auto", false, false), "live only"));
  CHECK(has(refusal("vdrc,random,random:auto", true), "twice"));  // one random column at most
  for (const std::string& bad : {"crc", "crc,crc", "x,y", "crc,random"})
    CHECK(has(refusal(bad), "--compare '" + bad + "'"));
}

TEST_CASE("compare_params: every option shared, only the law differs") {
  Params base = live(Law::Vdrc);
  base.gamma = 7.5;
  base.n = 13;
  const auto ps = compare_params(base, parse_compare("bizon,crc", false));
  REQUIRE(ps.size() == 2);
  CHECK(ps[0].law == Law::Bizon);
  CHECK(ps[1].law == Law::Crc);
  for (const Params& p : ps) {
    CHECK(p.gamma == 7.5);
    CHECK(p.n == 13);
    CHECK(p.seed == base.seed);
  }
}

TEST_CASE("LockStep: lock-stepped columns read the same clock and equal lone columns bit for bit") {
  // Two columns of the same law and seed stepped together on two threads give identical numbers, and each
  // equals a Session stepped alone: lock-step only decides when a column runs, never what it computes.
  // A CRC column beside them runs on the same clock.
  std::unique_ptr<Session> a, b, c, lone;
  LockStep lock(3);
  REQUIRE(lock.size() == 3);
  std::vector<Session*> cols = {fresh(a, live(Law::Vdrc)), fresh(b, live(Law::Vdrc)),
                                fresh(c, live(Law::Crc))};
  fresh(lone, live(Law::Vdrc));
  // Uneven chunks, ending on and off the sample grid.
  double t = 0;
  for (double dt : {0.05, 0.37, 1.0, 0.1, 2.45, 3.0}) {
    t += dt;
    lock.advance_to(cols, t);
    for (Session* s : cols) CHECK(s->engine().time_cycles() == t);
  }
  lone->advance_to(t);
  const Observables oa = a->observables(), ob = b->observables(), ol = lone->observables(),
                    oc = c->observables();
  CHECK(oa.samples > 50);
  CHECK(oa.collisions > 100);
  for (const Observables* o : {&ob, &ol}) {
    CHECK(o->collisions == oa.collisions);
    CHECK(o->samples == oa.samples);
    CHECK(o->lambda == oa.lambda);
    CHECK(o->zbar == oa.zbar);
    CHECK(o->tau_d_f == oa.tau_d_f);
  }
  CHECK(a->measurement().r_all.counts == lone->measurement().r_all.counts);
  CHECK(a->measurement().v_hist.counts == lone->measurement().v_hist.counts);
  CHECK(oc.samples == oa.samples);        // the same sample grid
  CHECK(oc.collisions != oa.collisions);  // and another law
}

TEST_CASE(
    "LockStep: every job runs once per call, on k threads, the first error is rethrown after all finish") {
  LockStep lock(4);
  std::atomic<int> runs{0};
  std::vector<std::thread::id> who(4);
  lock.run([&](int i) {
    ++runs;
    who[static_cast<std::size_t>(i)] = std::this_thread::get_id();
  });
  CHECK(runs == 4);
  CHECK(who[0] == std::this_thread::get_id());  // job 0 on the caller's thread
  for (int i = 1; i < 4; ++i) CHECK(who[static_cast<std::size_t>(i)] != who[0]);
  std::atomic<int> finished{0};
  CHECK_THROWS_WITH_AS(lock.run([&](int i) {
    if (i == 2) throw std::runtime_error("column 2 failed");
    ++finished;
  }),
                       "column 2 failed", std::runtime_error);
  CHECK(finished == 3);            // the others ran to the end
  lock.run([&](int) { ++runs; });  // still usable
  CHECK(runs == 8);
  LockStep single(1);
  int n = 0;
  single.run([&](int i) { n += i + 1; });
  CHECK(n == 1);
  std::vector<Session*> too_many(2, nullptr);
  CHECK_THROWS_AS(single.advance_to(too_many, 1.0), std::invalid_argument);
}
