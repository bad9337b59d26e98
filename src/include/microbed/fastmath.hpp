#pragma once
// Exact-enough elementary functions for the hot path of the restitution laws.
//
// root5(x) = x^(1/5) for the viscoelastic laws: x = m·2^e splits into 2^(e/5) (a 5-entry table times
// an exact power of two) and m^(1/5) for m in [1,2): a 256-entry table at m_k = 1 + k/256 times
// (m/m_k)^(1/5) = (1+δ)^(1/5), δ < 1/256, by its binomial series to δ⁵ (truncation < 1e-16).
// Matches std::pow(x, 0.2) to a few ulp (tests check 1e-12 relative); about 4x cheaper than libm's pow.
#include <cmath>
#include <cstdint>
#include <cstring>

namespace microbed::fastmath {

struct Root5Tables {
  double inv[256], root[256], pow2_fifth[5];
  Root5Tables() {
    for (int k = 0; k < 256; ++k) {
      const double mk = 1.0 + k / 256.0;
      inv[k] = 1.0 / mk;
      root[k] = std::pow(mk, 0.2);
    }
    for (int r = 0; r < 5; ++r) pow2_fifth[r] = std::pow(2.0, r / 5.0);
  }
};
inline const Root5Tables& root5_tables() {
  static const Root5Tables t;
  return t;
}

inline double root5(double x) {
  if (!(x >= 0x1p-1000) || !(x <= 0x1p1000)) return x == 0 ? 0.0 : std::pow(x, 0.2);
  const Root5Tables& T = root5_tables();
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const int e = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  const std::uint64_t mbits = (bits & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL;
  double m;
  std::memcpy(&m, &mbits, sizeof m);
  const int k = static_cast<int>((mbits >> 44) & 0xff);
  const double d = m * T.inv[k] - 1.0;
  constexpr double a1 = 0.2, a2 = -0.08, a3 = 0.048, a4 = -0.0336, a5 = 0.025536;
  const double p = 1.0 + d * (a1 + d * (a2 + d * (a3 + d * (a4 + d * a5))));
  const int q = (e >= 0) ? e / 5 : -((-e + 4) / 5);  // floor(e / 5)
  const int rem = e - 5 * q;
  double y = T.root[k] * T.pow2_fifth[rem] * p;
  std::uint64_t ybits;
  std::memcpy(&ybits, &y, sizeof ybits);
  ybits += static_cast<std::uint64_t>(static_cast<std::int64_t>(q)) << 52;  // y · 2^q, no overflow here
  std::memcpy(&y, &ybits, sizeof y);
  return y;
}

}  // namespace microbed::fastmath
