// Batch-means error bars when the series stays correlated for about as long as a batch: the model factor
// correlation_error_factor() against synthetic AR(1) replicas, and the run's warning and
// error_correlation_factor against the scatter over seeds of λ and Z̄ in near-elastic CRC columns (where
// τ_D f, the time over which the column's state relaxes, exceeds the paper protocol's batches), in short
// runs of the default, and in the default (no warning).
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core_helpers.hpp"
#include "microbed/measure.hpp"
#include "microbed/run.hpp"

using namespace microbed;
using microbed::testing::rel;

TEST_CASE("correlation_error_factor: limits") {
  CHECK(correlation_error_factor(100, 0) == 1.0);
  CHECK(correlation_error_factor(0, 5) == 1.0);
  // x = L / tau = 1000: f = 1 - (1 - e^-1000)/1000 = 0.999 exactly in doubles, factor 1/sqrt(0.999)
  // (1 + tau/(2L) to 4e-7); round-off in expm1, the division and sqrt: a few 1e-16.
  CHECK(rel(correlation_error_factor(1000, 1), 1 / std::sqrt(0.999), 1e-14));
  // x = 1e-4 (small-x series): f = x/2 (1 - x/3 + x²/12), factor = sqrt(2/x) (1 + x/6) to O(x³) = 1e-12.
  CHECK(rel(correlation_error_factor(1, 1e4), std::sqrt(2e4) * (1 + 1e-4 / 6), 1e-11));
  // The small-x series and the closed form meet at x = 1e-3 without a step: evaluated 1e-12 (relative)
  // either side, they differ by the series' truncation (x³/24 next term x⁴/120: x³/60 relative in f, half
  // that in the factor, 8e-12), the closed form's cancellation (1 - 0.9995: 2e-16 × 2000 = 4e-13) and the
  // true change (1e-12): 3e-11 bounds all three; a dropped series term would be x/3 = 3e-4 off.
  CHECK(rel(correlation_error_factor(1e-3 * (1 - 1e-12), 1), correlation_error_factor(1e-3 * (1 + 1e-12), 1),
            3e-11));
  double prev = 1;
  for (double tau = 0.1; tau < 1e3; tau *= 2) {  // grows with tau at fixed L
    const double f = correlation_error_factor(10, tau);
    CHECK(f > prev);
    prev = f;
  }
}

TEST_CASE("correlation_error_factor predicts how much too small batch means are for an AR(1) series") {
  // x_t = phi x_{t-1} + noise with phi = e^{-1/tau}: exponential autocorrelation, tau samples. 100000
  // samples give 48 batches of 2048 (L/tau = 1.02): the factor is 1.64. Over M replicas the scatter of the
  // means has a relative standard error 1/sqrt(2M) (5 % at M = 200); 4 of those is the tolerance.
  const double tau = 2000, phi = std::exp(-1 / tau), k = std::sqrt(1 - phi * phi);
  constexpr int kM = 200;
  constexpr std::uint64_t kN = 100000;
  std::mt19937_64 rng(21);
  std::normal_distribution<double> g;
  double s = 0, s2 = 0, e2 = 0, L = 0;
  for (int m = 0; m < kM; ++m) {
    BatchMean b;
    double x = g(rng);
    for (std::uint64_t t = 0; t < kN; ++t) {
      b.add(x);
      x = phi * x + k * g(rng);
    }
    s += b.mean();
    s2 += b.mean() * b.mean();
    e2 += b.error() * b.error();
    L = static_cast<double>(b.batch_size());
  }
  const double mean = s / kM, sd = std::sqrt((s2 - kM * mean * mean) / (kM - 1)), rms = std::sqrt(e2 / kM);
  const double factor = correlation_error_factor(L, tau);
  MESSAGE("AR(1), tau = " << tau << ", batches of " << L << ": scatter / batch-means error = " << sd / rms
                          << ", model factor " << factor);
  const double tol = 4 / std::sqrt(2.0 * kM);
  // 1 / sqrt(1 - (1 - e^-x)/x) at x = 2048/2000 = 1.024: 1 / sqrt(1 - 0.64084/1.024) = 1.63479.
  const double x = L / tau;
  CHECK(rel(factor, 1 / std::sqrt(1 - (1 - std::exp(-x)) / x), 1e-12));
  CHECK(rel(factor, 1.63479, 1e-5));
  CHECK(std::fabs(sd / (rms * factor) - 1) < tol);
  CHECK(sd / rms * (1 - tol) > 1);  // the uncorrected error is too small, by more than 4 standard errors
}

namespace {
struct SeedScatter {
  double ratio_raw[3], ratio_corrected[3];  // seed sd / rms error: λ, Z̄, τ_D f
  int warned = 0, runs = 0;
  double factor = 0;  // mean error_correlation_factor
};
SeedScatter over_seeds(Params p, int seeds) {
  std::vector<RunResult> rs;
  for (int s = 1; s <= seeds; ++s) {
    p.seed = static_cast<std::uint64_t>(s);
    rs.push_back(run_protocol(p));
  }
  SeedScatter out;
  out.runs = seeds;
  for (const auto& r : rs) {
    out.factor += r.error_correlation_factor / seeds;
    for (const auto& w : r.warnings)
      if (w.find("error bars") != std::string::npos) ++out.warned;
  }
  auto ratio = [&](double RunResult::*val, double RunResult::*err, bool corrected) {
    double m = 0, v = 0, e2 = 0;
    for (const auto& r : rs) m += r.*val / seeds;
    for (const auto& r : rs) {
      v += (r.*val - m) * (r.*val - m) / (seeds - 1);
      const double e = r.*err * (corrected ? r.error_correlation_factor : 1.0);
      e2 += e * e / seeds;
    }
    return std::sqrt(v / e2);
  };
  double RunResult::*vals[3] = {&RunResult::lambda, &RunResult::zbar, &RunResult::tau_d_f};
  double RunResult::*errs[3] = {&RunResult::lambda_err, &RunResult::zbar_err, &RunResult::tau_d_f_err};
  for (int q = 0; q < 3; ++q) {
    out.ratio_raw[q] = ratio(vals[q], errs[q], false);
    out.ratio_corrected[q] = ratio(vals[q], errs[q], true);
  }
  return out;
}
// Over M seeds the seed sd has a relative standard error 1/sqrt(2(M-1)) (0.11 for 40; the rms error bar
// over M runs scatters far less, 1/sqrt(2 · 49 batches · M) = 0.016); 4 of those, so a re-rolled
// trajectory fails a check by chance with p ≈ 6e-5 per check.
double tol(int seeds) {
  return 4 / std::sqrt(2.0 * (seeds - 1));
}
constexpr int kSeeds = 40;
const double kTol = tol(kSeeds);
}  // namespace

TEST_CASE("near-elastic CRC (r = 0.99): error bars too small by the predicted factor, and the run says so") {
  // Paper protocol at N = 10, 1e-4 g, Γ = 10: τ_D f ≈ 140 cycles, batches of 102 cycles, factor ≈ 1.9
  // (64 seeds: seed sd / error 1.74–1.81 for λ, Z̄ and τ_D f; 0.93–0.97 with the factor).
  Params p;
  p.law = Law::Crc;
  p.r_c = 0.99;
  const SeedScatter s = over_seeds(p, kSeeds);
  MESSAGE("r = 0.99: factor " << s.factor << "; seed sd / error (λ, Z̄, τ_D f): " << s.ratio_raw[0] << ", "
                              << s.ratio_raw[1] << ", " << s.ratio_raw[2] << "; with the factor "
                              << s.ratio_corrected[0] << ", " << s.ratio_corrected[1] << ", "
                              << s.ratio_corrected[2]);
  CHECK(s.warned == s.runs);
  CHECK(s.factor > kErrorCorrelationWarn);
  for (int q = 0; q < 2; ++q) {  // λ and Z̄ (τ_D f's paired error, printed above, is not the factor's)
    // The plain error bars are too small by the predicted factor (1.9: 40 seeds resolve it from 1 at 4
    // standard errors only as a ratio to the factor, |raw/factor - 1| < 0.45 implies raw > 1.04).
    CHECK(std::fabs(s.ratio_raw[q] / s.factor - 1) < kTol);
    CHECK(std::fabs(s.ratio_corrected[q] - 1) < kTol);
  }
}

TEST_CASE("the default VDRC column: batches much longer than τ_D f, error bars right, no warning") {
  const SeedScatter s = over_seeds(Params{}, kSeeds);
  MESSAGE("default: factor " << s.factor << "; seed sd / error (λ, Z̄, τ_D f): " << s.ratio_raw[0] << ", "
                             << s.ratio_raw[1] << ", " << s.ratio_raw[2]);
  CHECK(s.warned == 0);
  CHECK(s.factor < 1.1);
  // The seed scatter is the error bar times the (small) predicted factor, within 4 standard errors.
  for (int q = 0; q < 3; ++q) CHECK(std::fabs(s.ratio_raw[q] / s.factor - 1) < kTol);
}

TEST_CASE("a short default run: λ's error bar too small by the factor, and the warning says so") {
  // 300 cycles: batches of 6.4 cycles against τ_D f ≈ 11: factor ≈ 2.0 (64 seeds: λ 1.76, Z̄ 1.92; τ_D f's
  // paired error is too large instead, seed sd / error 0.56, which the warning does not claim).
  Params p;
  p.cycles = 300;
  const SeedScatter s = over_seeds(p, 64);  // short runs: 64 seeds cost less than 40 long ones
  const double t = tol(64);
  MESSAGE("300 cycles: factor " << s.factor << "; seed sd / error (λ, Z̄, τ_D f): " << s.ratio_raw[0] << ", "
                                << s.ratio_raw[1] << ", " << s.ratio_raw[2] << "; λ, Z̄ with the factor "
                                << s.ratio_corrected[0] << ", " << s.ratio_corrected[1]);
  CHECK(s.warned == s.runs);
  for (int q = 0; q < 2; ++q) {
    CHECK(s.ratio_raw[q] > 1 / (1 - t));
    CHECK(std::fabs(s.ratio_corrected[q] - 1) < t);
  }
}
