// Benchmark (never a test): the dashboard's compare mode. Usage: microbed_bench_compare [SECONDS] [OUT_DIR]
//  1. each law alone, flat out: collisions per wall second (the single-column rate);
//  2. crc,vdrc flat out, not recording: each column's rate and its ratio to its single-column rate, the
//     UI's frame time (compose_screen at 160x45 on the frames as published) and the fps that leaves;
//  3. crc,vdrc,bizon,mcnamara-falcon flat out and recording PNGs into OUT_DIR: command latency (post ->
//     the frame announcing it), the UI's frame time, frames recorded.
// Figures: docs/TUI.md "Compare mode".
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "microbed/compare.hpp"
#include "microbed/engine.hpp"
#include "microbed/tui/record.hpp"
#include "microbed/tui/screen.hpp"
#include "microbed/tui/sim.hpp"

using namespace microbed;
using namespace microbed::tui;
using clk = std::chrono::steady_clock;

namespace {
double secs(clk::time_point a, clk::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Collisions per wall second of each column over `wall_s`, after a 0.5 s start; and the UI's frame time.
struct Rates {
  std::vector<double> coll_per_s;
  double ui_ms = 0;  // median compose time of one screen
};
Rates measure(Simulator& sim, double wall_s) {
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  auto total = [&](const Frame& f) {
    std::vector<double> c;
    if (f.cols.empty()) c.push_back(static_cast<double>(f.snap.collisions));
    for (const ColumnFrame& k : f.cols) c.push_back(static_cast<double>(k.snap.collisions));
    return c;
  };
  const auto f0 = sim.frame();
  const auto c0 = total(*f0);
  const auto t0 = clk::now();
  std::vector<double> ui;
  ScreenState ss;
  while (secs(t0, clk::now()) < wall_s) {
    const auto f = sim.frame();
    const auto a = clk::now();
    track_heights(ss, *f);
    const Grid g = compose_screen(*f, 45, 160, ss, Style{true, true});
    ui.push_back(secs(a, clk::now()) * 1e3);
    std::this_thread::sleep_for(std::chrono::milliseconds(25));  // the dashboard's frame interval
  }
  const auto f1 = sim.frame();
  const double wall = secs(t0, clk::now());
  const auto c1 = total(*f1);
  Rates r;
  for (std::size_t i = 0; i < c0.size(); ++i) r.coll_per_s.push_back((c1[i] - c0[i]) / wall);
  std::sort(ui.begin(), ui.end());
  r.ui_ms = ui.empty() ? 0 : ui[ui.size() / 2];
  return r;
}
}  // namespace

int main(int argc, char** argv) {
  const double wall = argc > 1 ? std::max(1.0, std::atof(argv[1])) : 4.0;
  const std::string out =
      argc > 2 ? argv[2] : (std::filesystem::temp_directory_path() / "microbed-bench-compare").string();
  Params p = scenario::paper_default();  // N = 10, Γ = 10, 10⁻⁴ g
  const std::vector<Law> laws = {Law::Crc, Law::Vdrc, Law::Bizon, Law::McNamaraFalcon};
  std::vector<double> alone;
  for (Law l : laws) {
    Params q = p;
    q.law = l;
    SimOptions o;
    o.speed = 0;
    Simulator sim(q, o);
    sim.start();
    alone.push_back(measure(sim, wall).coll_per_s.front());
    sim.stop();
    std::printf("alone %-16s %10.0f collisions/s\n", std::string(law_name(l)).c_str(), alone.back());
  }
  {
    SimOptions o;
    o.speed = 0;
    o.compare = parse_compare("crc,vdrc", false);
    Simulator sim(p, o);
    sim.start();
    const Rates r = measure(sim, wall);
    sim.stop();
    for (std::size_t i = 0; i < 2; ++i)
      std::printf("compare crc,vdrc: %-5s %10.0f collisions/s = %.2f of alone\n", i ? "vdrc" : "crc",
                  r.coll_per_s[i], r.coll_per_s[i] / alone[i]);
    std::printf(
        "compare crc,vdrc: UI frame (compose 160x45) median %.2f ms -> %.0f fps possible, the dashboard "
        "draws every 25 ms\n",
        r.ui_ms, 1000.0 / (25.0 + r.ui_ms));
  }
  {
    std::filesystem::create_directories(out);
    SimOptions o;
    o.speed = 0;
    o.compare = parse_compare("crc,vdrc,bizon,mcnamara-falcon", false);
    o.sink = make_png_sink(out);
    Simulator sim(p, o);
    sim.start();
    sim.post({Cmd::Record});
    std::vector<double> lat;
    ScreenState ss;
    std::vector<double> ui;
    const auto t0 = clk::now();
    for (int i = 0; secs(t0, clk::now()) < wall; ++i) {
      const auto id = sim.frame()->message_id;
      const auto a = clk::now();
      sim.post({Cmd::Gamma, (i % 2) ? -0.1 : 0.1});
      while (sim.frame()->message_id == id) std::this_thread::sleep_for(std::chrono::microseconds(200));
      lat.push_back(secs(a, clk::now()) * 1e3);
      const auto f = sim.frame();
      const auto b = clk::now();
      track_heights(ss, *f);
      compose_screen(*f, 45, 160, ss, Style{true, true});
      ui.push_back(secs(b, clk::now()) * 1e3);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    const auto frames = sim.frame()->rec_frames;
    sim.post({Cmd::Record});
    sim.stop();
    std::sort(lat.begin(), lat.end());
    std::sort(ui.begin(), ui.end());
    std::printf(
        "compare 4 laws, recording: command latency median %.1f ms, worst %.1f ms (%zu commands); UI frame "
        "median %.2f ms; %llu frames recorded into %s\n",
        lat[lat.size() / 2], lat.back(), lat.size(), ui[ui.size() / 2],
        static_cast<unsigned long long>(frames), out.c_str());
  }
  return 0;
}
