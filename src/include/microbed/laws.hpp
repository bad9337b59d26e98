#pragma once
// Restitution laws r(v), v = |relative normal speed| at impact (docs/PHYSICS.md §2), and the
// deterministic RNG used by the random law and the initial state.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "microbed/fastmath.hpp"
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

class RestitutionLaw {
 public:
  RestitutionLaw() = default;
  explicit RestitutionLaw(const Params& p);
  // r for an impact at relative speed v (m/s); rng is used by the random law only.
  double operator()(double v, Rng& rng) const {
    switch (kind_) {
      case Kind::Crc:
        return rc_;
      case Kind::Vdrc:
        // 1 - (1-ε)(v/vc)^(1/5), the constant (1-ε) vc^(-1/5) folded into the root's exponent table (w5_):
        // no multiplication before or after the root on the collision's path.
        if (!(v < vc_)) return eps_;
        return v >= 0x1p-1000 ? 1.0 - fastmath::root5_scaled(v, w5_.data())
                              : 1.0 - one_m_eps_ * fastmath::root5(v * inv_vc_);
      case Kind::Bizon: {
        if (!(v < vc_)) return eps_;
        const double s = std::sqrt(v * inv_vc_);
        return 1.0 - one_m_eps_ * s * std::sqrt(s);  // x^(3/4) = sqrt(x) sqrt(sqrt(x))
      }
      case Kind::McNamaraFalcon:
        return v < vc_ ? 1.0 - one_m_eps_ * fastmath::root5(v * inv_vc_)
                       : eps_ / std::sqrt(std::sqrt(v * inv_vc_));
      case Kind::Random:
        return pdf_.sample(rng.uniform());
      // --fast-math off: the definitions through libm's pow.
      case Kind::VdrcLibm:
        return v < vc_ ? 1.0 - one_m_eps_ * std::pow(v * inv_vc_, 0.2) : eps_;
      case Kind::BizonLibm:
        return v < vc_ ? 1.0 - one_m_eps_ * std::pow(v * inv_vc_, 0.75) : eps_;
      case Kind::McNamaraFalconLibm:
        return v < vc_ ? 1.0 - one_m_eps_ * std::pow(v * inv_vc_, 0.2) : eps_ * std::pow(v * inv_vc_, -0.25);
    }
    return rc_;
  }
  Law law() const { return law_; }
  const PiecewisePdf& pdf() const { return pdf_; }

 private:
  // The law and its arithmetic (fast roots, or libm's pow with Params::fast_math off).
  enum class Kind { Crc, Vdrc, Bizon, McNamaraFalcon, Random, VdrcLibm, BizonLibm, McNamaraFalconLibm };
  Law law_ = Law::Crc;
  Kind kind_ = Kind::Crc;
  double rc_ = 0.92, eps_ = 0.92, one_m_eps_ = 0.08, vc_ = 1, inv_vc_ = 1;
  PiecewisePdf pdf_;
  std::vector<double> w5_;  // VDRC: (1-ε) vc^(-1/5) 2^((e-1023)/5) for every biased exponent e
};

}  // namespace microbed
