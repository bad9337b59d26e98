#pragma once
// Exact-enough elementary functions for the hot path of the restitution laws.
//
// root5(x) = x^(1/5) for the viscoelastic laws: x = m·2^e splits into 2^(e/5) (a table over the biased
// exponent) and m^(1/5) for m in [1,2): with m_k = 1 + k/256 the top 8 bits of m (so h = m - m_k < 1/256 is
// exact: m_k is m with its low 44 bits cleared), the Taylor polynomial of degree 5 in h around m_k, one
// 64-byte table line of coefficients per k (truncation < 1e-16 relative). The path from x to the result is
// a subtraction, Estrin's scheme and one multiplication: no division, no reciprocal table on the chain.
// Matches std::pow(x, 0.2) to ~10 ulp (tests check 1e-12 relative); about 4x cheaper than libm's pow.
// root5_scaled folds a constant factor into the exponent table (the VDRC law's (1-ε) vc^(-1/5)).
//
// sincos(x) for the plate phase: Cody–Waite reduction by π/2 (π/2 split in a 33-bit head, exact for
// |k| < 2^20, and a 53-bit tail) and fdlibm's minimax kernels on [-π/4, π/4] (error < 1 ulp of the
// kernel). For |x| <= 2^19 π/2 the result is within 2 ulp of the correctly rounded value (test
// core_laws.cpp against std::sin/std::cos); larger or non-finite arguments go to libm. No branches on
// the data but the range check: the quadrant is selected arithmetically.
#include <cmath>
#include <cstdint>
#include <cstring>

namespace microbed::fastmath {

struct Root5Tables {
  // For m in [m_k, m_k + 1/256), m_k = 1 + k/256: m^(1/5) = sum_j c[k][j] h^j, h = m - m_k (exact), the
  // Taylor coefficients c_j = binom(1/5, j) m_k^(1/5 - j) to j = 5. pow2e[e + 1023] = 2^(e/5) (e unbiased).
  alignas(64) double c[256][8];  // one cache line per entry (6 used)
  double pow2e[2048];
  Root5Tables() {
    for (int k = 0; k < 256; ++k) {
      const long double mk = 1.0L + k / 256.0L;
      long double b = 1.0L;  // binom(1/5, j)
      for (int j = 0; j < 6; ++j) {
        c[k][j] = static_cast<double>(b * std::pow(mk, 0.2L - j));
        b = b * (0.2L - j) / (j + 1);
      }
    }
    for (int e = -1023; e <= 1024; ++e) pow2e[e + 1023] = static_cast<double>(std::pow(2.0L, e / 5.0L));
  }
};
// Built once at start-up (namespace scope: no guard on the hot path).
inline const Root5Tables kRoot5Tables{};

// x^(1/5) times a scale that depends on the binary exponent only: P(h) · w[e], e the biased exponent of x.
// With w = pow2e this is x^(1/5); a caller folds a constant factor c into w (w[e] = c · 2^((e-1023)/5)) to
// get c · x^(1/5) for one rounding less and no multiplication on the path. x must be in [2^-1000, 2^1000].
inline double root5_scaled(double x, const double* w) {
  const Root5Tables& T = kRoot5Tables;
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const int e = static_cast<int>(bits >> 52);  // biased exponent (x > 0)
  const std::uint64_t mbits = (bits & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL;
  const std::uint64_t kbits = mbits & 0xfffff00000000000ULL;  // m_k: m with its low 44 bits cleared
  double m, mk;
  std::memcpy(&m, &mbits, sizeof m);
  std::memcpy(&mk, &kbits, sizeof mk);
  const int k = static_cast<int>((mbits >> 44) & 0xff);
  const double h = m - mk;  // exact
  const double* c = T.c[k];
  // Estrin's scheme: independent pairs, then powers of h.
  const double h2 = h * h, h4 = h2 * h2;
  const double p = (c[0] + h * c[1]) + h2 * (c[2] + h * c[3]) + h4 * (c[4] + h * c[5]);
  return p * w[e];
}

inline double root5(double x) {
  if (!(x >= 0x1p-1000) || !(x <= 0x1p1000)) return x == 0 ? 0.0 : std::pow(x, 0.2);
  return root5_scaled(x, kRoot5Tables.pow2e);
}

struct SinCos {
  double s, c;
};

inline SinCos sincos(double x) {
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPio2Hi = 1.57079632673412561417e+00;  // first 33 bits of π/2
  constexpr double kPio2Lo = 6.07710050650619224932e-11;  // π/2 - kPio2Hi
  constexpr double kLimit = 823549.6;                     // 2^19 π/2
  if (!(std::fabs(x) <= kLimit)) return {std::sin(x), std::cos(x)};
  // Round x·2/π to the nearest integer by the 1.5·2^52 shift (exact for |x·2/π| < 2^51, no SSE4.1
  // needed); the low bits of the shifted sum are the quadrant.
  constexpr double kShift = 0x1.8p52;
  const double shifted = x * kTwoOverPi + kShift;
  const double kf = shifted - kShift;
  std::uint64_t qbits;
  std::memcpy(&qbits, &shifted, sizeof qbits);
  const double r = (x - kf * kPio2Hi) - kf * kPio2Lo;  // x - kf·kPio2Hi is exact
  const double z = r * r;
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  // The kernels' polynomials by Estrin's scheme (the evaluation is latency-bound: the plate search
  // waits for every sin/cos); same coefficients, same error bound to within rounding of the small terms.
  const double z2 = z * z, z4 = z2 * z2;
  const double ps = (S1 + z * S2) + z2 * (S3 + z * S4) + z4 * (S5 + z * S6);
  const double pc = (C1 + z * C2) + z2 * (C3 + z * C4) + z4 * (C5 + z * C6);
  const double sr = r + r * z * ps;
  // cos r = 1 - z/2 + z²·P(z), with the 1 - z/2 part computed as fdlibm's kernel does (w = 1 - hz plus
  // the rounding error of w), so that the result is good to < 1 ulp for |r| up to π/4.
  const double hz = 0.5 * z;
  const double w = 1.0 - hz;
  const double cr = w + (((1.0 - w) - hz) + z2 * pc);
  // Quadrant q = k mod 4 -> (sin, cos) = q 0: (s, c); 1: (c, -s); 2: (-s, -c); 3: (-c, s). Selected by
  // bit masks: the quadrant is unpredictable, a branch on it would mispredict half the time.
  const std::uint64_t q = qbits & 3u;
  const std::uint64_t swap = 0 - (q & 1u);            // all ones for odd quadrants
  const std::uint64_t neg_s = (q & 2u) << 62;         // sign of sin: quadrants 2, 3
  const std::uint64_t neg_c = ((q + 1u) & 2u) << 62;  // sign of cos: quadrants 1, 2
  std::uint64_t sb, cb;
  std::memcpy(&sb, &sr, sizeof sb);
  std::memcpy(&cb, &cr, sizeof cb);
  const std::uint64_t ob = ((sb & ~swap) | (cb & swap)) ^ neg_s;
  const std::uint64_t pb = ((cb & ~swap) | (sb & swap)) ^ neg_c;
  SinCos out;
  std::memcpy(&out.s, &ob, sizeof ob);
  std::memcpy(&out.c, &pb, sizeof pb);
  return out;
}

}  // namespace microbed::fastmath
