#include "microbed/laws.hpp"

#include <algorithm>
#include <cstring>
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

namespace {
int sign_of(double x) {
  return (x > 0) - (x < 0);
}
// The end slope of a PCHIP: the three-point formula, kept monotone (Fritsch & Carlson; as SciPy's pchip).
double end_slope(double h0, double h1, double d0, double d1) {
  const double s = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
  if (sign_of(s) != sign_of(d0)) return 0;
  if (sign_of(d0) != sign_of(d1) && std::fabs(s) > 3 * std::fabs(d0)) return 3 * d0;
  return s;
}
}  // namespace

PchipTable::PchipTable(const std::vector<double>& v, const std::vector<double>& r) : x_(v) {
  const std::size_t n = v.size();
  if (n < 2 || r.size() != n) throw std::invalid_argument("a table of r(v) needs at least two rows of v,r");
  for (std::size_t i = 1; i < n; ++i)
    if (!(v[i] > v[i - 1])) throw std::invalid_argument("a table of r(v) needs strictly increasing v");
  if (!(v[0] >= 0)) throw std::invalid_argument("a table of r(v) needs v >= 0");
  std::vector<double> h(n - 1), d(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = v[i + 1] - v[i];
    d[i] = (r[i + 1] - r[i]) / h[i];
  }
  // Slopes at the rows: Fritsch–Butland's weighted harmonic mean inside (0 at a local extremum), which
  // keeps each interval's cubic monotone (the Fritsch–Carlson condition); a straight line for two rows.
  slope_.assign(n, d[0]);
  if (n > 2) {
    for (std::size_t k = 1; k + 1 < n; ++k) {
      if (sign_of(d[k - 1]) * sign_of(d[k]) <= 0) {
        slope_[k] = 0;
        continue;
      }
      const double w1 = 2 * h[k] + h[k - 1], w2 = h[k] + 2 * h[k - 1];
      slope_[k] = (w1 + w2) / (w1 / d[k - 1] + w2 / d[k]);
    }
    slope_[0] = end_slope(h[0], h[1], d[0], d[1]);
    slope_[n - 1] = end_slope(h[n - 2], h[n - 3], d[n - 2], d[n - 3]);
  }
  coef_.resize(4 * (n - 1));
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double m0 = slope_[i], m1 = slope_[i + 1];
    coef_[4 * i] = r[i];
    coef_[4 * i + 1] = m0;
    coef_[4 * i + 2] = (3 * d[i] - 2 * m0 - m1) / h[i];
    coef_[4 * i + 3] = (m0 + m1 - 2 * d[i]) / (h[i] * h[i]);
  }
  r_lo_ = r.front();
  r_hi_ = r.back();
  // The buckets: every key (the double's top bits) from the first row's to the last row's, each starting
  // at the interval that holds its lowest value. With v_0 = 0 the first bucket is the one just below the
  // second row's, and every speed below it (keys clamped to the first) starts at interval 0.
  const auto key_of = [](double x) {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b >> kShift;
  };
  key0_ = v[0] > 0 ? key_of(v[0]) : std::max<std::uint64_t>(key_of(v[1]), 1) - 1;
  const std::uint64_t key1 = key_of(v[n - 1]);
  start_.resize(key1 - key0_ + 1);
  std::size_t i = 0;
  for (std::uint64_t k = key0_; k <= key1; ++k) {
    const std::uint64_t b = k << kShift;
    double lo;
    std::memcpy(&lo, &b, sizeof lo);
    while (i + 2 < n && x_[i + 1] <= lo) ++i;
    start_[k - key0_] = static_cast<std::uint32_t>(i);
  }
}

RestitutionLaw::RestitutionLaw(const Params& p)
    : law_(p.law), rc_(p.r_c), eps_(p.eps), one_m_eps_(1.0 - p.eps), vc_(p.vc()), inv_vc_(1.0 / p.vc()) {
  const LawEntry& e = law_entry(p.law);
  kind_ = p.fast_math ? e.fast : e.libm;
  if (p.law == Law::Random) pdf_ = PiecewisePdf(p.r_pdf_edges, p.r_pdf_density);
  if (p.law == Law::Table) table_ = PchipTable(p.r_table_v, p.r_table_r);
  if (p.law == Law::Vdrc) {
    // Rounded once from extended precision: (1-ε) vc^(-1/5) 2^((e-1023)/5).
    w5_.resize(2048);
    const long double scale = (1.0L - p.eps) / std::pow(static_cast<long double>(p.vc()), 0.2L);
    for (int e = 0; e < 2048; ++e) w5_[e] = static_cast<double>(scale * std::pow(2.0L, (e - 1023) / 5.0L));
  }
}

}  // namespace microbed
