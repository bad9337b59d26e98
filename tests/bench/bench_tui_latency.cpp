// Benchmark (never a test): how fast the dashboard's simulation thread answers a command while it runs a
// dense column flat out, and its pace at a speed limit. Usage: microbed_bench_tui_latency [COMMANDS]
// Prints the median and worst command latency (post -> new frame announcing it) and the cycles per wall
// second reached at a 20 cyc/s limit. Figures: docs/TUI.md.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "microbed/engine.hpp"
#include "microbed/tui/sim.hpp"

using namespace microbed;
using namespace microbed::tui;
using clk = std::chrono::steady_clock;

int main(int argc, char** argv) {
  const int k = argc > 1 ? std::max(1, std::atoi(argv[1])) : 21;
  Params p = scenario::paper_default();
  p.g_scale = 1.0;
  p.n = 30;  // dense and busy
  SimOptions o;
  o.speed = 0;  // flat out
  Simulator sim(p, o);
  sim.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::vector<double> lat;
  for (int i = 0; i < k; ++i) {
    const auto id = sim.frame()->message_id;
    const auto t0 = clk::now();
    sim.post({Cmd::Gamma, (i % 2) ? -0.1 : 0.1});
    while (sim.frame()->message_id == id) std::this_thread::sleep_for(std::chrono::microseconds(200));
    lat.push_back(std::chrono::duration<double>(clk::now() - t0).count() * 1e3);
  }
  sim.stop();
  std::sort(lat.begin(), lat.end());
  std::printf("command latency flat out (N = 30, %d commands): median %.2f ms, worst %.2f ms\n", k,
              lat[lat.size() / 2], lat.back());
  SimOptions s;
  s.speed = 20;
  Simulator paced(scenario::paper_default(), s);
  paced.start();
  const auto t0 = clk::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  const double cyc = paced.frame()->snap.t_cycles;
  const double wall = std::chrono::duration<double>(clk::now() - t0).count();
  paced.stop();
  std::printf("speed limit 20 cyc/s: %.2f cyc/s over %.1f s of wall time\n", cyc / wall, wall);
  return 0;
}
