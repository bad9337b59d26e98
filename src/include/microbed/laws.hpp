#pragma once
// Restitution laws r(v), v = |relative normal speed| at impact (docs/PHYSICS.md §2), and the
// deterministic RNG used by the random law and the initial state.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "microbed/fastmath.hpp"
#include "microbed/law_table.hpp"
#include "microbed/params.hpp"

namespace microbed {

// xoshiro256** seeded by splitmix64: fast, and the same stream on every platform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1) { reseed(seed); }
  void reseed(std::uint64_t seed);
  std::uint64_t next();
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0,1)
  // The generator's whole state (checkpoints).
  std::array<std::uint64_t, 4> state() const { return {s_[0], s_[1], s_[2], s_[3]}; }
  void set_state(const std::array<std::uint64_t, 4>& s) {
    for (int i = 0; i < 4; ++i) s_[i] = s[i];
  }

 private:
  std::uint64_t s_[4];
};

// A PDF of r given as a histogram (edges k+1, densities k); sampled by inverse CDF, exactly
// piecewise uniform inside each bin.
class PiecewisePdf {
 public:
  PiecewisePdf() = default;
  PiecewisePdf(std::vector<double> edges, std::vector<double> density);
  bool empty() const { return edges_.empty(); }
  double sample(double u) const;  // u in [0,1)
  double mean() const;
  const std::vector<double>& edges() const { return edges_; }
  const std::vector<double>& density() const { return density_; }

 private:
  std::vector<double> edges_, density_, cdf_;
};

// A measured r(v): the monotone cubic (PCHIP, Fritsch–Carlson/Butland slopes) through the rows (v_i, r_i),
// r_0 below v_0 and r_{n-1} from v_{n-1} on (docs/PHYSICS.md §2). Precomputed: each interval's cubic in
// t = v - v_i, and for every sixteenth of a binade of v (the top bits of the double) the first interval
// it can fall in, so that an evaluation is a bit shift, a load, a step or two and a Horner cubic.
class PchipTable {
 public:
  PchipTable() = default;
  PchipTable(const std::vector<double>& v, const std::vector<double>& r);
  bool empty() const { return x_.empty(); }
  double operator()(double v) const {
    if (!(v > x_.front())) return r_lo_;
    if (!(v < x_.back())) return r_hi_;
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    const std::uint64_t key = bits >> kShift;
    std::size_t i = start_[key > key0_ ? key - key0_ : 0];
    while (v >= x_[i + 1]) ++i;
    const double t = v - x_[i];
    const double* k = &coef_[4 * i];
    return k[0] + t * (k[1] + t * (k[2] + t * k[3]));
  }
  // The slopes dr/dv at the rows (tests).
  const std::vector<double>& slopes() const { return slope_; }

 private:
  static constexpr int kShift = 52 - 4;  // 4 mantissa bits: 16 buckets per binade
  std::vector<double> x_, coef_, slope_;
  std::vector<std::uint32_t> start_;
  std::uint64_t key0_ = 0;
  double r_lo_ = 0, r_hi_ = 0;
};

class RestitutionLaw {
 public:
  RestitutionLaw() = default;
  explicit RestitutionLaw(const Params& p);
  // r for an impact at relative speed v (m/s); rng is used by the random law only.
  double operator()(double v, Rng& rng) const {
    switch (kind_) {
      case LawEval::Crc:
        return rc_;
      case LawEval::Vdrc:
        // 1 - (1-ε)(v/vc)^(1/5), the constant (1-ε) vc^(-1/5) folded into the root's exponent table (w5_):
        // no multiplication before or after the root on the collision's path.
        if (!(v < vc_)) return eps_;
        return v >= 0x1p-1000 ? 1.0 - fastmath::root5_scaled(v, w5_.data())
                              : 1.0 - one_m_eps_ * fastmath::root5(v * inv_vc_);
      case LawEval::Bizon: {
        if (!(v < vc_)) return eps_;
        const double s = std::sqrt(v * inv_vc_);
        return 1.0 - one_m_eps_ * s * std::sqrt(s);  // x^(3/4) = sqrt(x) sqrt(sqrt(x))
      }
      case LawEval::McNamaraFalcon:
        return v < vc_ ? 1.0 - one_m_eps_ * fastmath::root5(v * inv_vc_)
                       : eps_ / std::sqrt(std::sqrt(v * inv_vc_));
      case LawEval::Random:
        return pdf_.sample(rng.uniform());
      case LawEval::Table:
        return table_(v);
      // --fast-math off: the definitions through libm's pow.
      case LawEval::VdrcLibm:
        return v < vc_ ? 1.0 - one_m_eps_ * std::pow(v * inv_vc_, 0.2) : eps_;
      case LawEval::BizonLibm:
        return v < vc_ ? 1.0 - one_m_eps_ * std::pow(v * inv_vc_, 0.75) : eps_;
      case LawEval::McNamaraFalconLibm:
        return v < vc_ ? 1.0 - one_m_eps_ * std::pow(v * inv_vc_, 0.2) : eps_ * std::pow(v * inv_vc_, -0.25);
    }
    return rc_;
  }
  Law law() const { return law_; }
  const PiecewisePdf& pdf() const { return pdf_; }
  const PchipTable& table() const { return table_; }

 private:
  // The law and its arithmetic (the law table's fast or libm evaluation, by Params::fast_math).
  Law law_ = Law::Crc;
  LawEval kind_ = LawEval::Crc;
  double rc_ = 0.92, eps_ = 0.92, one_m_eps_ = 0.08, vc_ = 1, inv_vc_ = 1;
  PiecewisePdf pdf_;
  PchipTable table_;
  std::vector<double> w5_;  // VDRC: (1-ε) vc^(-1/5) 2^((e-1023)/5) for every biased exponent e
};

}  // namespace microbed
