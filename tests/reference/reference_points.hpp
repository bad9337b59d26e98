#pragma once
// The points of the reference table (tests/data/reference_table.csv): laws × g × Γ at N = 10 and 30, all
// fluidised (the engine rarely rests or merges there: the table records its contact_time_fraction and
// tc_elastic_fraction). Shared by microbed_reference_table and the test that reads the table.
#include "microbed/params.hpp"

namespace microbed::reference {

struct Point {
  const char* name;
  Law law;
  int n;
  double g_scale, gamma;
  int seeds = 16;        // the table's runs: independent seeds ...
  double cycles = 2000;  // ... of this many cycles each
};

inline constexpr Point kPoints[] = {
    {"crc-n10-g-G10", Law::Crc, 10, 1, 10},
    {"crc-n10-1e-4g-G5", Law::Crc, 10, 1e-4, 5},
    {"vdrc-n10-g-G10", Law::Vdrc, 10, 1, 10},
    {"vdrc-n10-1e-4g-G10", Law::Vdrc, 10, 1e-4, 10},
    {"bizon-n10-g-G10", Law::Bizon, 10, 1, 10},
    {"bizon-n10-1e-4g-G10", Law::Bizon, 10, 1e-4, 10},
    {"mcnamara-falcon-n10-g-G10", Law::McNamaraFalcon, 10, 1, 10},
    {"mcnamara-falcon-n10-1e-4g-G5", Law::McNamaraFalcon, 10, 1e-4, 5},
    {"random-n10-1e-4g-G10", Law::Random, 10, 1e-4, 10},
    {"vdrc-n30-1e-4g-G10", Law::Vdrc, 30, 1e-4, 10, 8, 500},
    {"vdrc-n30-1e-4g-G20", Law::Vdrc, 30, 1e-4, 20, 8, 500},
    {"bizon-n30-1e-4g-G10", Law::Bizon, 30, 1e-4, 10, 8, 500},
};

// The warm-up of the table's runs and of the test's engine runs, collisions per rod: at these points the
// column collides 8-200 times a cycle, so 3000 per rod is >= 150 cycles, many times the longest τ_D f
// (~45 cycles), from the initial stack to the steady state.
inline constexpr double kWarmup = 3000;

// The point's parameters (law random: r uniform on [0.8, 1]); everything else at its default.
inline Params point_params(const Point& pt) {
  Params p;
  p.law = pt.law;
  p.n = pt.n;
  p.g_scale = pt.g_scale;
  p.gamma = pt.gamma;
  p.warmup = kWarmup;
  if (pt.law == Law::Random) {
    p.r_pdf_edges = {0.8, 1.0};
    p.r_pdf_density = {5.0};
  }
  return p;
}

}  // namespace microbed::reference
