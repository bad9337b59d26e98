// Analysis: spectra and autocorrelations of synthetic sequences, eq. 2 on known λ_c(r) and P(r), fits.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include "microbed/analysis.hpp"

using namespace microbed::analysis;

namespace {
// A deterministic noisy periodic sequence: period p (collisions) plus uniform noise.
std::vector<double> periodic(std::size_t n, double period, double noise, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = 0.95 + 0.02 * std::sin(2 * M_PI * i / period) + noise * u(rng);
  return x;
}
}  // namespace

TEST_CASE("good_fft_size is 7-smooth and minimal") {
  CHECK(good_fft_size(1) == 1);
  CHECK(good_fft_size(11) == 12);
  CHECK(good_fft_size(1000) == 1000);
  CHECK(good_fft_size(1001) == 1008);
  CHECK(good_fft_size(20'000'000) == 20'000'000);
}

TEST_CASE("autocorrelation matches the direct sum") {
  auto x = periodic(5000, 37.0, 0.01, 3);
  auto ac = autocorrelation(x, 100);
  REQUIRE(ac.c.size() == 101);
  CHECK(ac.c[0] == doctest::Approx(1.0).epsilon(1e-12));
  double mean = 0;
  for (double v : x) mean += v;
  mean /= x.size();
  double c0 = 0;
  for (double v : x) c0 += (v - mean) * (v - mean);
  c0 /= x.size();
  for (std::size_t k : {1u, 18u, 37u, 100u}) {
    double s = 0;
    for (std::size_t i = 0; i + k < x.size(); ++i) s += (x[i] - mean) * (x[i + k] - mean);
    s /= (x.size() - k);
    CHECK(ac.c[k] == doctest::Approx(s / c0).epsilon(1e-9));
  }
  // Period 37: C(37) near +1·(signal share), C(18) near −1·(signal share).
  CHECK(ac.c[37] > 0.5);
  CHECK(ac.c[18] < -0.5);
}

TEST_CASE("constant sequence: no correlation, flagged") {
  std::vector<double> x(1000, 0.92);
  auto ac = autocorrelation(x, 10);
  CHECK(ac.constant);
  CHECK(ac.c[3] == 0.0);
  auto s = power_spectrum(x, 128);
  CHECK(s.constant);
  CHECK(dominant_periods(s, 3, 10).empty());
}

TEST_CASE("spectrum of a periodic sequence peaks at its period") {
  const double period = 37.0, cpc = 12.5;  // collisions per plate cycle
  auto x = periodic(200'000, period, 0.02, 7);
  for (std::size_t seg : {std::size_t{0}, std::size_t{4096}}) {
    auto s = power_spectrum(x, seg);
    auto peaks = dominant_periods(s, 3, cpc);
    REQUIRE(!peaks.empty());
    const double df = 1.0 / s.segment;  // frequency resolution
    // The period is resolved within one frequency bin.
    CHECK(std::abs(peaks[0].freq - 1.0 / period) < df);
    CHECK(peaks[0].period_cycles == doctest::Approx(peaks[0].period_collisions / cpc));
    CHECK(peaks[0].prominence > 100);
    // Parseval: Σ S Δf = variance, relative (the variance is 3.3e-4: doctest's Approx with its scale 1
    // would compare it absolutely). One segment: exact up to round-off over 2e5 terms (sqrt(2e5) × 1e-16
    // ≈ 5e-14; 1.3e-14 measured): 1e-12.
    // Welch segments of 4096: each segment's windowed power scatters by ~ sqrt(2/4096) = 2 % around the
    // variance for the noise part, 1/sqrt(48 segments) of that averaged (0.3 %), plus the removed per-
    // segment means and the window's edge loss for the sine (< 1 %): 2 % bounds them.
    double sum = 0;
    for (double p : s.power) sum += p * df;
    CHECK(std::fabs(sum / s.variance - 1) < (seg ? 0.02 : 1e-12));
  }
}

TEST_CASE("white noise has a flat spectrum (no dominant period)") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.9, 1.0);
  std::vector<double> x(1 << 18);
  for (auto& v : x) v = u(rng);
  auto s = power_spectrum(x, 4096);  // 127 segments averaged
  // Welch average of K ≈ 127 segments: relative scatter ~ 1/sqrt(K) ≈ 0.09, max over 2048 bins ≲ 1.5.
  CHECK(peak_to_median(s) < 1.6);
  auto ac = autocorrelation(x, 50);
  for (int k = 1; k <= 50; ++k) CHECK(std::abs(ac.c[k]) < 5.0 / std::sqrt(double(x.size())));
  auto lb = log_binned(s, 30);
  CHECK(lb.freq.size() <= 30);
  CHECK(lb.freq.size() > 10);
}

TEST_CASE("eq. 2 integration on a known lambda_c(r) and P(r)") {
  // f(r) = 2 + 3r is exact under linear interpolation; P uniform on [0.9, 1).
  Table1D f;
  for (int j = 0; j <= 10; ++j) {
    const double r = 0.9 + 0.01 * j;
    f.x.push_back(r);
    f.y.push_back(2 + 3 * r);
    f.yerr.push_back(0.1);
  }
  std::vector<double> edges, dens;
  for (int b = 0; b <= 40; ++b) edges.push_back(0.9 + 0.0025 * b);
  dens.assign(40, 10.0);  // unit mass on [0.9, 1.0]
  auto e = integrate_against_pdf(f, edges, dens, 0.99);
  CHECK(e.mass == doctest::Approx(1.0));
  CHECK(e.value == doctest::Approx(2 + 3 * 0.95).epsilon(1e-12));
  CHECK(e.below_mass == doctest::Approx(0.0));
  CHECK(e.above_mass == doctest::Approx(0.0));
  CHECK(e.tail_mass == doctest::Approx(0.1));
  CHECK(e.tail_contribution == doctest::Approx(0.1 * (2 + 3 * 0.995)).epsilon(1e-12));
  // Error: Σ w_j² σ² with w_j = 0.1 for interior nodes, 0.05 at the ends.
  CHECK(e.error == doctest::Approx(0.1 * std::sqrt(9 * 0.01 + 2 * 0.0025)).epsilon(1e-9));
  double wsum = 0;
  for (double w : e.weights) wsum += w;
  CHECK(wsum == doctest::Approx(1.0));

  // A convex f(r) = 1/(1.001 - r) (grows fast at r → 1, like λ_c): piecewise-linear quadrature
  // converges with refinement, and the coarse grid overestimates (convex function).
  Table1D g;
  for (int j = 0; j <= 64; ++j) {
    const double r = 0.9 + 0.099 * (1 - std::pow(1 - j / 64.0, 2.0));  // denser near 0.999
    g.x.push_back(r);
    g.y.push_back(1 / (1.001 - r));
  }
  std::vector<double> e2, d2;
  for (int b = 0; b <= 99; ++b) e2.push_back(0.9 + 0.001 * b);
  d2.assign(99, 1.0 / 0.099);  // uniform on [0.9, 0.999]
  auto fine = integrate_against_pdf(g, e2, d2);
  auto coarse = integrate_against_pdf(coarsened(g), e2, d2);
  const double exact = std::log(0.101 / 0.002) / 0.099;
  CHECK(std::abs(fine.value - exact) / exact < 0.01);
  CHECK(coarse.value > fine.value);
  CHECK(std::abs(coarse.value - exact) > std::abs(fine.value - exact));

  // PDF mass beyond the last node is held at the last value and reported.
  Table1D h{{0.9, 0.95}, {1.0, 2.0}, {}};
  auto t = integrate_against_pdf(h, {0.9, 1.0}, {10.0});
  CHECK(t.above_mass == doctest::Approx(0.5));
  CHECK(t.above_contribution == doctest::Approx(1.0));
  CHECK(t.value == doctest::Approx(0.5 * 1.5 + 1.0));
}

TEST_CASE("weighted line and power-law fits") {
  std::vector<double> x{1, 2, 3, 4, 5, 6}, y, e;
  for (double v : x) {
    y.push_back(0.5 + 2.0 * v + (static_cast<int>(v) % 2 ? 0.01 : -0.01));
    e.push_back(0.01);
  }
  auto f = fit_line(x, y, e);
  REQUIRE(f.ok);
  // The exact least-squares answer (equal weights): slope = Σ(x-x̄)(y-ȳ)/Σ(x-x̄)², intercept = ȳ - slope x̄,
  // errors σ/sqrt(Sxx) and σ sqrt(1/n + x̄²/Sxx), χ² = Σ residual²/σ². Here the ±0.01 alternation tilts the
  // line to slope 2 - 0.03/17.5 and intercept 0.506. Round-off of a QR solve of 6 rows: ~1e-15; 1e-12.
  {
    double xm = 0, ym = 0;
    for (std::size_t i = 0; i < x.size(); ++i) xm += x[i] / 6, ym += y[i] / 6;
    double sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      sxx += (x[i] - xm) * (x[i] - xm), sxy += (x[i] - xm) * (y[i] - ym);
    const double slope = sxy / sxx, icpt = ym - slope * xm;
    double chi2 = 0;
    for (std::size_t i = 0; i < x.size(); ++i) chi2 += std::pow((y[i] - icpt - slope * x[i]) / 0.01, 2);
    CHECK(std::fabs(slope - (2 - 0.03 / 17.5)) < 1e-12);
    CHECK(std::fabs(icpt - 0.506) < 1e-12);
    CHECK(std::fabs(f.slope - slope) < 1e-12 * slope);
    CHECK(std::fabs(f.intercept - icpt) < 1e-12 * icpt);
    CHECK(std::fabs(f.slope_err - 0.01 / std::sqrt(sxx)) < 1e-12 * f.slope_err);
    CHECK(std::fabs(f.intercept_err - 0.01 * std::sqrt(1.0 / 6 + xm * xm / sxx)) < 1e-12 * f.intercept_err);
    CHECK(std::fabs(f.chi2 - chi2) < 1e-9 * chi2);
  }
  CHECK(f.dof == 4);
  std::vector<double> py;
  for (double v : x) py.push_back(3.0 * std::pow(v, 1.5));
  auto p = fit_power_law(x, py);
  REQUIRE(p.ok);
  CHECK(p.slope == doctest::Approx(1.5).epsilon(1e-9));
  CHECK(std::exp(p.intercept) == doctest::Approx(3.0).epsilon(1e-9));
  auto m = mean_err({1.0, 2.0, 3.0});
  CHECK(m.mean == doctest::Approx(2.0));
  CHECK(m.err == doctest::Approx(1.0 / std::sqrt(3.0)));
}
