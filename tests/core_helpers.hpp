#pragma once
// Shared helpers of the core tests.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "microbed/engine.hpp"

namespace microbed::testing {

// A column of n rods under `law` at Γ and g/g0, every other parameter at its default.
inline Params column_params(Law law, int n, double gamma, double g_scale) {
  Params p;
  p.law = law;
  p.n = n;
  p.gamma = gamma;
  p.g_scale = g_scale;
  return p;
}

// A PDF of r uniform on [lo, hi] for law random.
inline void uniform_r_pdf(Params& p, double lo = 0.8, double hi = 1.0) {
  p.r_pdf_edges = {lo, hi};
  p.r_pdf_density = {1.0 / (hi - lo)};
}

// A measured law (law table) sampled from VDRC's formula with p's ε and v_c: `per_decade` rows a decade,
// log-spaced from 1e-7 v_c to 10 v_c (25 a decade: 201 rows, v_c itself among them, so the kink is a row).
inline void vdrc_r_table(Params& p, int per_decade = 25) {
  p.law = Law::Table;
  p.r_table = "vdrc-sampled";
  p.r_table_hash = "0";
  p.r_table_v.clear();
  p.r_table_r.clear();
  const double vc = p.vc();
  for (int k = 0; k <= 8 * per_decade; ++k) {
    const double x = std::pow(10.0, -7.0 + static_cast<double>(k) / per_decade);  // v / v_c
    p.r_table_v.push_back(x * vc);
    p.r_table_r.push_back(x < 1 ? 1 - (1 - p.eps) * std::pow(x, 0.2) : p.eps);
  }
}

// What a law needs besides its parameters: a PDF for random, a table for table.
inline void law_data(Params& p) {
  if (p.law == Law::Random) uniform_r_pdf(p);
  if (p.law == Law::Table) vdrc_r_table(p);
}

// Combined statistical tolerance: k standard errors of a difference of two independent estimates. k = 4:
// a fixed-seed check that a re-rolled trajectory (any engine change) fails by chance with p = 6e-5.
inline double k_sigma(double e1, double e2, double k = 4) {
  return k * std::sqrt(e1 * e1 + e2 * e2);
}

// doctest's Approx compares |a - b| < eps (scale + max(|a|, |b|)) with scale 1, so for values well
// below 1 its epsilon is absolute. rel() is a purely relative comparison: |a - b| < eps max(|a|, |b|).
inline bool rel(double a, double b, double eps) {
  return std::fabs(a - b) <= eps * std::max(std::fabs(a), std::fabs(b));
}

}  // namespace microbed::testing
