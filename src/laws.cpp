#include "microbed/laws.hpp"

#include <algorithm>
#include <stdexcept>

namespace microbed {

void Rng::reseed(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& s : s_) {  // splitmix64
    x += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = x;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    s = z ^ (z >> 31);
  }
}

std::uint64_t Rng::next() {
  auto rotl = [](std::uint64_t v, int k) { return (v << k) | (v >> (64 - k)); };
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

PiecewisePdf::PiecewisePdf(std::vector<double> edges, std::vector<double> density)
    : edges_(std::move(edges)), density_(std::move(density)) {
  if (edges_.size() != density_.size() + 1 || density_.empty())
    throw std::invalid_argument("PDF needs k+1 edges for k densities");
  cdf_.assign(edges_.size(), 0.0);
  for (size_t i = 0; i < density_.size(); ++i)
    cdf_[i + 1] = cdf_[i] + density_[i] * (edges_[i + 1] - edges_[i]);
  const double total = cdf_.back();
  if (!(total > 0)) throw std::invalid_argument("PDF has zero mass");
  for (auto& c : cdf_) c /= total;
  for (auto& d : density_) d /= total;
}

double PiecewisePdf::sample(double u) const {
  // First bin whose upper CDF exceeds u; uniform inside it.
  const auto it = std::upper_bound(cdf_.begin() + 1, cdf_.end(), u);
  size_t b = static_cast<size_t>(std::distance(cdf_.begin() + 1, it));
  if (b >= density_.size()) b = density_.size() - 1;
  while (b > 0 && density_[b] == 0) --b;
  const double lo = cdf_[b], hi = cdf_[b + 1];
  const double f = hi > lo ? (u - lo) / (hi - lo) : 0.5;
  return edges_[b] + std::clamp(f, 0.0, 1.0) * (edges_[b + 1] - edges_[b]);
}

double PiecewisePdf::mean() const {
  double m = 0;
  for (size_t i = 0; i < density_.size(); ++i)
    m += density_[i] * (edges_[i + 1] - edges_[i]) * 0.5 * (edges_[i] + edges_[i + 1]);
  return m;
}

RestitutionLaw::RestitutionLaw(const Params& p)
    : law_(p.law), rc_(p.r_c), eps_(p.eps), one_m_eps_(1.0 - p.eps), vc_(p.vc()), inv_vc_(1.0 / p.vc()) {
  switch (p.law) {
    case Law::Crc:
      kind_ = Kind::Crc;
      break;
    case Law::Vdrc:
      kind_ = p.fast_math ? Kind::Vdrc : Kind::VdrcLibm;
      break;
    case Law::Bizon:
      kind_ = p.fast_math ? Kind::Bizon : Kind::BizonLibm;
      break;
    case Law::McNamaraFalcon:
      kind_ = p.fast_math ? Kind::McNamaraFalcon : Kind::McNamaraFalconLibm;
      break;
    case Law::Random:
      kind_ = Kind::Random;
      break;
  }
  if (p.law == Law::Random) pdf_ = PiecewisePdf(p.r_pdf_edges, p.r_pdf_density);
  if (p.law == Law::Vdrc) {
    // Rounded once from extended precision: (1-ε) vc^(-1/5) 2^((e-1023)/5).
    w5_.resize(2048);
    const long double scale = (1.0L - p.eps) / std::pow(static_cast<long double>(p.vc()), 0.2L);
    for (int e = 0; e < 2048; ++e) w5_[e] = static_cast<double>(scale * std::pow(2.0L, (e - 1023) / 5.0L));
  }
}

}  // namespace microbed
