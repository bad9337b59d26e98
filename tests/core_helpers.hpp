#pragma once
// Shared helpers of the core tests.
#include <cmath>
#include <cstdint>
#include <vector>

#include "microbed/engine.hpp"

namespace microbed::testing {

// A PDF of r uniform on [lo, hi] for law random.
inline void uniform_r_pdf(Params& p, double lo = 0.8, double hi = 1.0) {
  p.r_pdf_edges = {lo, hi};
  p.r_pdf_density = {1.0 / (hi - lo)};
}

// Combined statistical tolerance: k standard errors of a difference.
inline double k_sigma(double e1, double e2, double k = 3.5) { return k * std::sqrt(e1 * e1 + e2 * e2); }

}  // namespace microbed::testing
