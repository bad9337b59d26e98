// The dashboard's simulation runner, driven without its thread (run_for) and with it.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "microbed/compare.hpp"
#include "microbed/engine.hpp"
#include "microbed/io.hpp"
#include "microbed/law_table.hpp"
#include "microbed/tui/save.hpp"
#include "microbed/tui/sim.hpp"
#include "tui_helpers.hpp"

using namespace microbed;
using namespace microbed::tui;
using namespace microbed::tui::test;

namespace {
// The same for the simulator's own thread: poll its frames.
template <class Pred>
bool poll_until(const Simulator& sim, Pred done, double deadline_s = 60) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!done(*sim.frame())) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > deadline_s)
      return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}
}  // namespace

TEST_CASE("command rules: g ladder, law cycle, speed ladder") {
  CHECK(next_g_scale(1.0, 1) == 1e-2);
  CHECK(next_g_scale(1e-4, 1) == 1.0);
  CHECK(next_g_scale(1.0, -1) == 1e-4);
  CHECK(next_g_scale(3e-3, 1) == 1e-3);  // off the ladder: to the nearest rung first
  Law l = Law::Crc;  // the cycle is the law table's order, every law once (the dashboard skips those it
  for (std::size_t k = 0; k < law_table().size(); ++k) l = next_law(l, 1);  // cannot run yet)
  CHECK(l == Law::Crc);
  CHECK(next_law(Law::Crc, -1) == law_table().back().law);
  CHECK(next_law(Law::Random, 1) == Law::Table);
  CHECK(next_law(Law::Vdrc, 1) == Law::Bizon);
  CHECK(next_speed(5, 1) == 10);
  CHECK(next_speed(0.1, -1) == 0.1);
  CHECK(next_speed(1000, 1) == 0.0);  // flat out
  CHECK(next_speed(0.0, -1) == 1000);
  CHECK(next_speed(0.0, 1) == 0.0);
  Histogram h(0, 1, 4);
  Params p;
  CHECK_FALSE(set_random_pdf(h, p));
  h.counts = {0, 0, 1, 3};
  h.total = 4;
  REQUIRE(set_random_pdf(h, p));
  CHECK(p.r_pdf_edges.size() == 5);
  CHECK(p.r_pdf_density[3] == doctest::Approx(3.0));  // 3/4 over a bin of 0.25
}

TEST_CASE("simulator: runs, samples at sample times, publishes observables") {
  SimOptions o;
  o.speed = 0;  // flat out
  Simulator sim(quick(), o);
  auto f0 = sim.frame();
  REQUIRE(f0);
  CHECK(f0->snap.t_cycles == 0);
  REQUIRE(run_until(sim, [](const Frame& f) { return f.snap.samples > 50 && f.series.size() > 10; }));
  auto f = sim.frame();
  CHECK(f->snap.t_cycles > 5);  // 10 samples per cycle
  CHECK(f->snap.samples > 50);
  CHECK(f->trace.size() > 50);
  CHECK(f->series.size() > 10);
  CHECK(std::isfinite(f->snap.lambda));
  CHECK(f->snap.lambda > 0);
  CHECK(std::isfinite(f->snap.tau_d_f));
  CHECK(f->snap.tau_d_f > 0);
  CHECK(f->snap.v_hist.total > 0);
  CHECK(f->snap.r_hist.total > 0);
  // Samples are exactly 1/10 cycle apart.
  for (size_t k = 1; k < f->trace.size(); ++k)
    CHECK(f->trace[k].t_cycles - f->trace[k - 1].t_cycles == doctest::Approx(0.1).epsilon(1e-9));
  CHECK(f->frame_id > f0->frame_id);
}

TEST_CASE("simulator: a parameter change applies, keeps the rods, restarts statistics and says so") {
  SimOptions o;
  o.speed = 0;
  Simulator sim(quick(), o);
  REQUIRE(run_until(sim, [](const Frame& f) { return f.snap.samples > 20; }));
  const auto before = sim.frame();
  sim.post({Cmd::Gamma, 1.0});
  sim.run_for(0.0);  // applies the pending command
  const auto after = sim.frame();
  CHECK(after->snap.params.gamma == doctest::Approx(11.0));
  CHECK(after->message.find("Gamma -> 11.00") != std::string::npos);
  CHECK(after->message.find("statistics restarted") != std::string::npos);
  CHECK(after->message_id > before->message_id);
  CHECK(after->stats_epoch > before->stats_epoch);
  CHECK(after->stats_since_cycles >= before->snap.t_cycles);
  CHECK(after->snap.t_cycles >= before->snap.t_cycles);  // same column, time goes on
  CHECK(after->snap.samples < before->snap.samples);

  sim.post({Cmd::GScale, 1});
  sim.post({Cmd::N, 2});
  sim.post({Cmd::Restitution, -0.02});
  sim.post({Cmd::Tc, 10});
  sim.run_for(0.0);
  const auto p = sim.frame()->snap.params;
  CHECK(p.g_scale == 1e-2);
  CHECK(p.n == 12);
  CHECK(sim.frame()->snap.z.size() == 12);
  CHECK(p.eps == doctest::Approx(0.90));
  // T multiplies the t_c in force (scaled: 1e-6 s at 1e-2 g) by 10 and fixes it from then on.
  CHECK(p.tc_rule == TcRule::Fixed);
  // Relative: t_c is far below 1 s, where doctest's Approx compares absolutely (1e-6 would pass). 1e-12 is
  // round-off of the product and the square root.
  CHECK(std::fabs(p.tc_s() - 1e-5) <= 1e-12 * 1e-5);
}

TEST_CASE("simulator: every law, random from the measured r histogram") {
  SimOptions o;
  o.speed = 0;
  Simulator sim(quick(), o);
  const auto have_r = [](const Frame& f) { return f.snap.r_hist.total > 0; };
  REQUIRE(run_until(sim, have_r));
  std::vector<Law> seen;
  for (int k = 0; k < 5; ++k) {
    sim.post({Cmd::Law, 1});
    sim.run_for(0.0);
    REQUIRE(run_until(sim, have_r));  // random needs a measured r histogram to draw from
    seen.push_back(sim.frame()->snap.params.law);
    CHECK(sim.frame()->error.empty());
  }
  CHECK(seen == std::vector<Law>{Law::Bizon, Law::McNamaraFalcon, Law::Random, Law::Crc, Law::Vdrc});
  // Right after a change the r histogram is empty: random is skipped with a message.
  sim.post({Cmd::Law, -1});  // vdrc -> crc
  sim.post({Cmd::Law, -1});  // crc -> random: no histogram yet -> skipped to mcnamara-falcon
  sim.run_for(0.0);
  CHECK(sim.frame()->snap.params.law == Law::McNamaraFalcon);
  CHECK(sim.frame()->message.find("random skipped") != std::string::npos);
  CHECK(sim.frame()->message.find("table skipped (no --r-table)") != std::string::npos);
}

TEST_CASE("simulator: law table joins the cycle when the column has a measured r(v)") {
  SimOptions o;
  o.speed = 0;
  Params p = quick();
  p.law = Law::Random;
  p.r_pdf_edges = {0.8, 1.0};
  p.r_pdf_density = {5.0};
  p.r_table = "measured.csv";
  p.r_table_v = {0.001, 0.01, 0.1};
  p.r_table_r = {0.99, 0.95, 0.9};
  Simulator sim(p, o);
  sim.post({Cmd::Law, 1});  // random -> table
  sim.run_for(0.0);
  CHECK(sim.frame()->snap.params.law == Law::Table);
  CHECK(sim.frame()->error.empty());
  CHECK(sim.frame()->message.find("law -> table") != std::string::npos);
  const auto moved = [](const Frame& f) { return f.snap.t_cycles > 1; };
  REQUIRE(run_until(sim, moved));
  CHECK(sim.frame()->snap.collisions > 0);
}

TEST_CASE("simulator: pause, one event, one cycle, reset, new seed, speed") {
  SimOptions o;
  o.speed = 0;
  o.paused = true;
  Simulator sim(quick(), o);
  sim.run_for(0.05);
  CHECK(sim.frame()->snap.t_cycles == 0);
  CHECK(sim.frame()->paused);
  for (int k = 0; k < 20 && sim.frame()->snap.t_cycles == 0; ++k) {
    sim.post({Cmd::StepEvent});
    sim.run_for(0.0);
  }
  const double t1 = sim.frame()->snap.t_cycles;
  CHECK(t1 > 0);
  CHECK(sim.frame()->message.find("one event") != std::string::npos);
  sim.post({Cmd::StepCycle});
  // To the next whole cycle (t = 1), then paused again: wait until the clock gets there.
  REQUIRE(run_until(sim, [](const Frame& f) { return f.snap.t_cycles >= 1.0 - 1e-9; }));
  sim.run_for(0.05);  // paused now: the clock must not move any further
  CHECK(sim.frame()->snap.t_cycles == doctest::Approx(1.0).epsilon(1e-9));
  CHECK(sim.frame()->paused);
  sim.post({Cmd::TogglePause});
  sim.run_for(0.0);
  CHECK_FALSE(sim.frame()->paused);
  REQUIRE(run_until(sim, [](const Frame& f) { return f.snap.t_cycles > 1.0; }));
  sim.post({Cmd::ResetStats});
  sim.run_for(0.0);
  CHECK(sim.frame()->message.find("reset - statistics restarted") != std::string::npos);
  const auto seed0 = sim.frame()->snap.params.seed;
  sim.post({Cmd::TogglePause});
  sim.post({Cmd::NewSeed});
  sim.run_for(0.0);
  CHECK(sim.frame()->message.find("fresh column") != std::string::npos);
  CHECK(sim.frame()->trace.empty());
  CHECK(sim.frame()->snap.params.seed != seed0);
  CHECK(sim.frame()->snap.t_cycles < 0.5);  // a fresh column from t = 0
  sim.post({Cmd::FlatOut});
  sim.run_for(0.0);
  CHECK(sim.frame()->speed == 5);
  sim.post({Cmd::Speed, 1});
  sim.run_for(0.0);
  CHECK(sim.frame()->speed == 10);
}

TEST_CASE("simulator thread: never ahead of its speed limit, and answers every command flat out") {
  {
    SimOptions o;
    o.speed = 20;
    Simulator sim(quick(), o);
    const auto t0 = std::chrono::steady_clock::now();
    sim.start();
    // It runs: one cycle gets done, however loaded the machine (the deadline only catches a hang).
    const bool ran = poll_until(sim, [](const Frame& f) { return f.snap.t_cycles > 1; });
    const double t = sim.frame()->snap.t_cycles;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sim.stop();
    CHECK(ran);
    // Never ahead of the target: 20 cycles per wall second since start, plus one cycle of slack (the
    // limiter paces per frame). One-sided: a loaded machine only falls behind, which this allows.
    CHECK(t <= 20 * wall + 1);
  }
  SimOptions o;
  o.speed = 0;
  Params p = quick();
  p.n = 30;  // dense and busy
  Simulator sim(p, o);
  sim.start();
  REQUIRE(poll_until(sim, [](const Frame& f) { return f.snap.t_cycles > 0; }));
  // Five commands while the thread runs flat out: each is applied and announced (its latency is a speed
  // number: tests/bench/bench_tui_latency.cpp measures it, docs/TUI.md records it).
  for (int k = 0; k < 5; ++k) {
    const auto id = sim.frame()->message_id;
    sim.post({Cmd::Gamma, 0.1});
    CHECK(poll_until(sim, [id](const Frame& f) { return f.message_id != id; }));
  }
  CHECK(sim.frame()->snap.params.gamma == doctest::Approx(10.5).epsilon(1e-12));
  sim.stop();
}

TEST_CASE("save: JSON and CSV of the current frame") {
  SimOptions o;
  o.speed = 0;
  Simulator sim(quick(), o);
  REQUIRE(run_until(sim, [](const Frame& f) { return !f.series.empty() && f.snap.r_hist.total > 0; }));
  const auto f = sim.frame();
  const auto dir = std::filesystem::temp_directory_path() / "microbed-tui-save-test";
  std::filesystem::remove_all(dir);
  const std::string path = save_frame(*f, dir.string(), "t");
  const auto j = nlohmann::json::parse(io::read_file(path));
  CHECK(j["params"]["gamma"] == 10.0);
  CHECK(j["params"]["law"] == "vdrc");
  CHECK(j["observables"]["lambda"].get<double>() == doctest::Approx(f->snap.lambda));
  // τ_D f's error: the paired estimate and <E>'s alone, both saved; they are different estimates.
  REQUIRE(!f->series.empty());
  const double e_pair = j["observables"]["tau_d_f_err"].get<double>();
  const double e_energy = j["observables"]["tau_d_f_err_from_energy"].get<double>();
  CHECK(e_pair == doctest::Approx(f->series.back().tau_d_f_err));
  CHECK(e_energy == doctest::Approx(f->series.back().tau_d_f_err_energy));
  CHECK(e_pair > 0);
  CHECK(e_energy > 0);
  CHECK(e_pair != e_energy);
  // How many times λ's and Z̄'s error bars are probably too small (short batches against τ_D f): saved too.
  const double factor = j["observables"]["error_correlation_factor"].get<double>();
  CHECK(factor == doctest::Approx(f->series.back().err_factor));
  CHECK(factor >= 1.0);
  CHECK(j["pdf_r"]["density"].size() == static_cast<size_t>(f->snap.r_hist.bins()));
  CHECK(j["state"]["z_m"].size() == 10);
  const std::string csv = io::read_file(dir / "t.csv");
  CHECK(csv.rfind("t_cycles,lambda,lambda_err,zbar,zbar_err,tau_d_f,tau_d_f_err\n", 0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == static_cast<long>(f->series.size()) + 1);
  // The space-time trace as an extended-XYZ trajectory: one frame per trace sample, N + 2 lines each, the
  // sample's time, the rods' heights and velocities to the last digit printed (17 significant).
  REQUIRE(!f->trace.empty());
  const std::string xyz = io::read_file(dir / "t.xyz");
  const std::size_t n = f->snap.z.size();
  CHECK(std::count(xyz.begin(), xyz.end(), '\n') == static_cast<long>(f->trace.size() * (n + 2)));
  CHECK(xyz.rfind(std::to_string(n) + "\nLattice=", 0) == 0);
  const TraceSample& last = f->trace.back();
  CHECK(xyz.find(fmt::format("cycle={:.17g}", last.t_cycles)) != std::string::npos);
  // position, velocity, unit mass, momentum (= velocity), id
  CHECK(xyz.find(fmt::format("Fe 0 0 {:.17g} 0 0 {:.17g} 1 0 0 {:.17g} {}\n", last.z.back(), last.v.back(),
                             last.v.back(), n - 1)) != std::string::npos);
  CHECK(last.v.size() == n);
  CHECK(last.time_s == doctest::Approx(last.t_cycles * f->snap.params.period()).epsilon(1e-12));
  std::filesystem::remove_all(dir);
  CHECK(save_stem(3).rfind("explore-", 0) == 0);
}
