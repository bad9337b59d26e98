#pragma once
// Shared by the dashboard's tests: a quick column and a runner loop that no machine's speed can fail.
#include <chrono>

#include "microbed/engine.hpp"
#include "microbed/tui/sim.hpp"

namespace microbed::tui::test {

// The paper's default column (N = 10, VDRC, Γ = 10) at g: short periods, many cycles per test second.
inline Params quick() {
  Params p = scenario::paper_default();
  p.g_scale = 1.0;
  return p;
}

// Run the simulator (without its thread) in short slices until `done(frame)` holds. The deadline (60 s of
// wall time, ~1000 times what an idle machine needs) only turns a hang into a failure.
template <class Pred>
bool run_until(Simulator& sim, Pred done, double deadline_s = 60) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!done(*sim.frame())) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > deadline_s)
      return false;
    sim.run_for(0.02);
  }
  return true;
}

}  // namespace microbed::tui::test
