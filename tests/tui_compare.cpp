// The dashboard's compare mode: layout, the composed screen, lock-stepped columns, recording.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "microbed/compare.hpp"
#include "microbed/engine.hpp"
#include "microbed/tui/compare_screen.hpp"
#include "microbed/tui/record.hpp"
#include "microbed/tui/screen.hpp"
#include "microbed/tui/sim.hpp"
#include "tui_helpers.hpp"

using namespace microbed;
using namespace microbed::tui;
using namespace microbed::tui::test;

namespace {
// A sink that keeps what it is given and can refuse (full).
struct FakeSink : FrameSink {
  std::vector<RecordFrame> got;
  bool full = false;
  int begins = 0, ends = 0;
  std::string begin(double) override {
    ++begins;
    return "rec-test";
  }
  bool push(RecordFrame&& f) override {
    if (full) return false;
    got.push_back(std::move(f));
    return true;
  }
  std::string end() override {
    ++ends;
    return "stopped";
  }
  std::uint64_t written() const override { return got.size(); }
  std::string error() const override { return {}; }
};
SimOptions compare_opts(const std::string& laws) {
  SimOptions o;
  o.speed = 0;
  o.compare = parse_compare(laws, false);
  return o;
}
}  // namespace

TEST_CASE("compare layout: full, compact, too small, panels inside the screen and apart") {
  for (int k = 2; k <= 4; ++k) {
    CAPTURE(k);
    CHECK(compare_layout(compare_full_rows(k) - 1, 200, k).compact);
    for (auto [r, c] :
         std::vector<std::pair<int, int>>{{compare_full_rows(k), kCompareFullCols}, {45, 160}, {60, 240}}) {
      const CompareLayout L = compare_layout(r, c, k);
      REQUIRE_FALSE(L.too_small);
      REQUIRE_FALSE(L.compact);
      REQUIRE(L.column.size() == static_cast<std::size_t>(k));
      const Rect screen{0, 0, r, c};
      std::vector<Rect> all = L.column;
      for (const Rect& x : {L.spacetime, L.table, L.plot, L.hist_v, L.hist_r}) all.push_back(x);
      for (std::size_t i = 0; i < all.size(); ++i) {
        CHECK(screen.contains(all[i]));
        CHECK_FALSE(all[i].empty());
        CHECK_FALSE(all[i].overlaps(L.status));
        CHECK_FALSE(all[i].overlaps(L.message));
        for (std::size_t j = i + 1; j < all.size(); ++j) CHECK_FALSE(all[i].overlaps(all[j]));
      }
      CHECK(L.table.h >= k + 3);  // a row per law
      CHECK(L.spacetime.h >= 3 * k + 2);
    }
    const CompareLayout C = compare_layout(24, 80, k);
    CHECK(C.compact);
    REQUIRE(C.block.size() == static_cast<std::size_t>(k));
    for (const Rect& b : C.block) CHECK(b.h >= 3);
    CHECK(compare_layout(2 + 3 * k, kCompareMinCols, k).compact);
    CHECK(compare_layout(1 + 3 * k, kCompareMinCols, k).too_small);
    CHECK(compare_layout(40, kCompareMinCols - 1, k).too_small);
  }
  CHECK(compare_layout(10, 40, 2).too_small);
}

TEST_CASE("ratio of independent values and its error") {
  const Ratio r = ratio_of(4.0, 0.04, 2.0, 0.02);
  CHECK(r.value == doctest::Approx(2.0));
  // Relative (the error is 0.028, where Approx's absolute epsilon would allow 4e-4 of it); 1e-12 is
  // round-off.
  CHECK(std::fabs(r.err - 2.0 * std::sqrt(2.0) * 0.01) <= 1e-12 * r.err);
  CHECK(std::isnan(ratio_of(1, 0, 0, 0).value));
  CHECK(std::isnan(ratio_of(NAN, 0, 1, 0).value));
}

TEST_CASE("compare mode: the columns run in lock-step, keys apply to all, laws stay distinct") {
  Simulator sim(quick(), compare_opts("crc,vdrc"));
  auto f0 = sim.frame();
  REQUIRE(f0->cols.size() == 2);
  CHECK(f0->cols[0].label == "crc");
  CHECK(f0->cols[1].label == "vdrc");
  REQUIRE(run_until(
      sim, [](const Frame& f) { return f.cols[0].snap.samples > 30 && f.cols[1].snap.samples > 30; }));
  // One cycle on, paused: every column's clock reads the same whole cycle.
  sim.post({Cmd::StepCycle});
  REQUIRE(run_until(sim, [](const Frame& f) { return f.paused; }));
  auto f = sim.frame();
  const double t = f->cols[0].snap.t_cycles;
  CHECK(t == std::floor(t));
  CHECK(f->cols[1].snap.t_cycles == t);
  CHECK(f->cols[0].snap.samples == f->cols[1].snap.samples);  // the same sample grid
  CHECK(f->cols[0].snap.params.law == Law::Crc);
  CHECK(f->cols[1].snap.params.law == Law::Vdrc);
  // The same seed, the same initial column: the same rods at t = 0 ... and other laws: other columns now.
  CHECK(f->cols[0].snap.z != f->cols[1].snap.z);
  // Γ for both, statistics restarted together.
  const auto epoch = f->stats_epoch;
  sim.post({Cmd::Gamma, 1.0});
  sim.run_for(0.0);
  f = sim.frame();
  CHECK(f->cols[0].snap.params.gamma == doctest::Approx(11.0));
  CHECK(f->cols[1].snap.params.gamma == doctest::Approx(11.0));
  CHECK(f->stats_epoch == epoch + 1);
  CHECK(f->cols[0].snap.samples <= 1);
  CHECK(f->cols[1].snap.samples <= 1);
  CHECK(f->message.find("every column") != std::string::npos);
  // Tab selects the second column; l changes its law, skipping the law the first column has.
  sim.post({Cmd::Select, 1});
  sim.post({Cmd::Law, 1});
  sim.run_for(0.0);
  f = sim.frame();
  CHECK(f->selected == 1);
  CHECK(f->cols[0].snap.params.law == Law::Crc);
  CHECK(f->cols[1].snap.params.law == Law::Bizon);
  CHECK(f->cols[1].label == "bizon");
  sim.post({Cmd::Law, -1});
  sim.post({Cmd::Law, -1});  // bizon -> vdrc -> (crc is taken) random: no histogram? it has one now
  sim.run_for(0.0);
  f = sim.frame();
  CHECK(f->cols[1].snap.params.law != Law::Crc);
  CHECK(f->cols[0].snap.params.law == Law::Crc);
  // A one-event step keeps the clocks together.
  sim.post({Cmd::StepEvent});
  sim.run_for(0.0);
  f = sim.frame();
  CHECK(f->cols[0].snap.t_cycles == f->cols[1].snap.t_cycles);
}

TEST_CASE("compare mode: a column equals the same law run alone") {
  // Lock-step decides when a column runs, not what it computes: after the same number of whole cycles the
  // CRC column of a comparison and a lone CRC dashboard column agree to the last bit.
  Params p = quick();
  p.law = Law::Crc;
  Simulator both(p, compare_opts("crc,vdrc"));
  SimOptions o;
  o.speed = 0;
  Simulator lone(p, o);
  for (Simulator* s : {&both, &lone}) {
    for (int k = 0; k < 5; ++k) {
      s->post({Cmd::StepCycle});
      s->run_for(0.0);
      REQUIRE(run_until(*s, [](const Frame& f) { return f.paused; }));
    }
  }
  const Snapshot a = both.frame()->cols[0].snap, b = lone.frame()->snap;
  CHECK(a.t_cycles == 5.0);
  CHECK(b.t_cycles == 5.0);
  CHECK(a.collisions == b.collisions);
  CHECK(a.z == b.z);
  CHECK(a.v == b.v);
  CHECK(a.lambda == b.lambda);
}

TEST_CASE("recording: frames at exact times, every law in each, the engine waits for a full sink") {
  auto sink = std::make_shared<FakeSink>();
  SimOptions o = compare_opts("crc,vdrc");
  o.sink = sink;
  o.record_every = 0.25;
  Simulator sim(quick(), o);
  REQUIRE(run_until(sim, [](const Frame& f) { return f.snap.t_cycles > 1; }));
  sim.post({Cmd::Record});
  sim.run_for(0.0);
  REQUIRE(sim.frame()->recording);
  CHECK(sink->begins == 1);
  REQUIRE(run_until(sim, [&](const Frame&) { return sink->got.size() >= 8; }));
  const double t0 = sink->got.front().snaps.front().t_cycles;
  for (std::size_t k = 0; k < sink->got.size(); ++k) {
    const RecordFrame& rf = sink->got[k];
    CHECK(rf.index == k);
    REQUIRE(rf.snaps.size() == 2);
    CHECK(rf.labels == std::vector<std::string>{"crc", "vdrc"});
    CHECK(rf.snaps[0].t_cycles == rf.snaps[1].t_cycles);
    CHECK(rf.snaps[0].t_cycles == doctest::Approx(t0 + 0.25 * static_cast<double>(k)).epsilon(1e-12));
  }
  CHECK(sim.frame()->rec_frames == sink->got.size());
  CHECK(status_text(*sim.frame(), true).find("REC") != std::string::npos);
  CHECK(compare_status_text(*sim.frame(), true).find("● REC") != std::string::npos);
  // Full: the columns stop at the next frame time (keys are still applied), and go on when it drains.
  sink->full = true;
  sim.run_for(0.2);
  const std::size_t n = sink->got.size();
  const double held = sim.frame()->snap.t_cycles;
  sim.run_for(0.2);
  CHECK(sim.frame()->snap.t_cycles == held);
  CHECK(held <= t0 + 0.25 * static_cast<double>(n) + 1e-9);
  sim.post({Cmd::Gamma, 0.5});
  sim.run_for(0.0);
  CHECK(sim.frame()->snap.params.gamma == doctest::Approx(10.5));
  sink->full = false;
  REQUIRE(run_until(sim, [&](const Frame&) { return sink->got.size() > n + 2; }));
  sim.post({Cmd::Record});
  sim.run_for(0.0);
  CHECK_FALSE(sim.frame()->recording);
  CHECK(sink->ends == 1);
  // Without a sink, R says why it cannot record.
  SimOptions none;
  Simulator plain(quick(), none);
  plain.post({Cmd::Record});
  plain.run_for(0.0);
  CHECK_FALSE(plain.frame()->recording);
  CHECK(plain.frame()->message.find("recording needs the renderer") != std::string::npos);
}

TEST_CASE("random:auto waits for 1000 VDRC values of r, then draws from that PDF") {
  Simulator sim(quick(), compare_opts("crc,vdrc,random:auto"));
  auto f = sim.frame();
  REQUIRE(f->cols.size() == 3);
  CHECK(f->cols[2].label == "random:auto");
  CHECK(f->cols[2].waiting);
  CHECK(f->cols[2].note.find("waiting for 1000 VDRC values of r") != std::string::npos);
  REQUIRE(
      run_until(sim, [](const Frame& fr) { return !fr.cols[2].waiting && fr.cols[2].snap.samples > 10; }));
  f = sim.frame();
  CHECK(f->cols[2].snap.params.law == Law::Random);
  CHECK_FALSE(f->cols[2].snap.params.r_pdf_density.empty());
  CHECK(f->cols[2].note.find("P(r) from") != std::string::npos);
  CHECK(f->cols[2].snap.t_cycles == f->cols[0].snap.t_cycles);  // on the others' clock
  // Its r values come from the VDRC column's range.
  CHECK(f->cols[2].snap.r_hist.total > 0);
}

TEST_CASE("compare screen: every law, its numbers and the ratio, compact and too-small fallbacks") {
  Frame f;
  for (Law l : {Law::Crc, Law::Vdrc}) {
    ColumnFrame c;
    c.label = std::string(law_name(l));
    c.snap.params = quick();
    c.snap.params.law = l;
    c.snap.z = {0.01, 0.02, 0.05};
    c.snap.v = {0, 0.1, -0.1};
    c.snap.t_cycles = 12.5;
    SeriesPoint sp;
    sp.t_cycles = 12;
    sp.lambda = l == Law::Crc ? 2.0 : 3.72;
    sp.lambda_err = 0.02;
    sp.zbar = 1.5;
    sp.zbar_err = 0.01;
    sp.tau_d_f = 5;
    sp.tau_d_f_err = 0.05;
    c.series = {sp, sp};
    f.cols.push_back(c);
  }
  f.snap = f.cols[0].snap;
  ScreenState ss;
  for (bool utf8 : {true, false}) {
    const std::string full = compose_screen(f, 40, 140, ss, Style{utf8, true}).text();
    MESSAGE("\n" << full);
    CHECK(full.find("crc") != std::string::npos);
    CHECK(full.find("vdrc") != std::string::npos);
    CHECK(full.find("compare") != std::string::npos);
    CHECK(full.find(utf8 ? "1.86±0.021" : "1.86+-0.021") != std::string::npos);  // λ_vdrc / λ_crc
    CHECK(full.find("ratios to crc") != std::string::npos);
    const std::string compact = compose_screen(f, 24, 80, ss, Style{utf8, true}).text();
    CHECK(compact.find("compact layout") != std::string::npos);
    CHECK(compact.find("vdrc") != std::string::npos);
    const std::string tiny = compose_screen(f, 10, 40, ss, Style{utf8, true}).text();
    CHECK(tiny.find("terminal too small") != std::string::npos);
  }
  // The laws' colours: distinct.
  std::vector<Color> seen;
  for (Law l : kAllLaws) {
    for (Color c : seen) CHECK(c != law_colour(l));
    seen.push_back(law_colour(l));
  }
}
