// The error of a ratio of means (τ_D = ⟨E⟩ / P_diss) from paired batch means, against the empirical
// scatter of the ratio over independent synthetic replicas; the per-interval dissipation rate against the
// run's P_diss; the velocity PDF's automatic range against the measured velocities of the default run.
#include <doctest/doctest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <vector>

#include "microbed/measure.hpp"
#include "microbed/run.hpp"

using namespace microbed;

namespace {

// Two series in lockstep: num_t = mu_a (1 + x_t), den_t = mu_d (1 + y_t), x and y AR(1) with coefficient
// phi, stationary relative sds s_a, s_d and innovations correlated with coefficient rho (so x and y are
// correlated with rho at equal times, and their means over a long window too).
struct Lockstep {
  double mu_a = 3.0, mu_d = 0.5, s_a = 0.5, s_d = 0.5, rho = 0.0, phi = 0.9;
};
void fill(const Lockstep& c, std::uint64_t n, std::mt19937_64& rng, BatchMean& a, BatchMean& d) {
  std::normal_distribution<double> g;
  const double k = std::sqrt(1 - c.phi * c.phi), q = std::sqrt(1 - c.rho * c.rho);
  double e1 = g(rng), e2 = c.rho * e1 + q * g(rng);
  double x = c.s_a * e1, y = c.s_d * e2;  // stationary start
  for (std::uint64_t t = 0; t < n; ++t) {
    a.add(c.mu_a * (1 + x));
    d.add(c.mu_d * (1 + y));
    e1 = g(rng);
    e2 = c.rho * e1 + q * g(rng);
    x = c.phi * x + k * c.s_a * e1;
    y = c.phi * y + k * c.s_d * e2;
  }
}

struct ReplicaStats {
  double est_rms = 0;       // sqrt(mean over replicas of ratio_rel_error²)
  double emp = 0;           // relative sd of the ratio over the replicas
  double quad_rms = 0;      // the two relative errors in quadrature (ignores the correlation)
  double num_only_rms = 0;  // the numerator's relative error alone (the old τ_D f error)
  double mean_corr = 0;     // mean batch correlation
  int replicas = 0;
};
ReplicaStats replicas(const Lockstep& c, int m, std::uint64_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  ReplicaStats s;
  s.replicas = m;
  double sum_r = 0, sum_r2 = 0;
  for (int i = 0; i < m; ++i) {
    BatchMean a, d;
    fill(c, n, rng, a, d);
    const double r = a.mean() / d.mean();
    sum_r += r;
    sum_r2 += r * r;
    const double e = ratio_rel_error(a, d);
    const double ea = a.error() / a.mean(), ed = d.error() / d.mean();
    s.est_rms += e * e;
    s.quad_rms += ea * ea + ed * ed;
    s.num_only_rms += ea * ea;
    s.mean_corr += batch_correlation(a, d);
  }
  const double mr = sum_r / m;
  s.emp = std::sqrt((sum_r2 - m * mr * mr) / (m - 1)) / mr;
  s.est_rms = std::sqrt(s.est_rms / m);
  s.quad_rms = std::sqrt(s.quad_rms / m);
  s.num_only_rms = std::sqrt(s.num_only_rms / m);
  s.mean_corr /= m;
  return s;
}

// Tolerance on est/emp − 1: the empirical sd over M replicas has a relative standard error 1/sqrt(2M);
// 4 of those, plus 3 % for the bias of batch means (correlation time 1/(1-φ) = 10 samples against
// batches of 1024: 1 + τ/(2L) ≈ 0.5 %, and the batch-means error of 32 batches is biased low by ~1/(4·32)
// ≈ 0.8 %) and of the linearisation of the ratio (second order in the relative errors ~1 %: 1e-4).
double tolerance(int m) {
  return 4 / std::sqrt(2.0 * m) + 0.03;
}

constexpr std::uint64_t kLen = 32768;  // exactly 32 batches of 1024
constexpr int kReplicas = 800;

}  // namespace

TEST_CASE("ratio_rel_error: uncorrelated numerator and denominator, against the scatter over replicas") {
  Lockstep c;
  const ReplicaStats s = replicas(c, kReplicas, kLen, 11);
  MESSAGE("uncorrelated: estimated " << s.est_rms << ", empirical " << s.emp << ", quadrature " << s.quad_rms
                                     << ", numerator only " << s.num_only_rms);
  CHECK(std::fabs(s.est_rms / s.emp - 1) < tolerance(kReplicas));
  // Without correlation the ratio's error is the quadrature sum; the numerator alone is √2 too small.
  CHECK(std::fabs(s.quad_rms / s.emp - 1) < tolerance(kReplicas));
  CHECK(s.num_only_rms / s.emp < 0.8);
  CHECK(std::fabs(s.mean_corr) < 0.05);
}

TEST_CASE("ratio_rel_error: strongly positively correlated, where the quadrature sum is far too large") {
  Lockstep c;
  c.rho = 0.95;
  c.s_d = 0.6;
  const ReplicaStats s = replicas(c, kReplicas, kLen, 12);
  MESSAGE("rho = 0.95: estimated " << s.est_rms << ", empirical " << s.emp << ", quadrature " << s.quad_rms
                                   << ", numerator only " << s.num_only_rms << ", batch correlation "
                                   << s.mean_corr);
  CHECK(std::fabs(s.est_rms / s.emp - 1) < tolerance(kReplicas));
  CHECK(s.quad_rms / s.emp > 2.5);      // 3.9 expected: what ignoring the correlation would give
  CHECK(s.num_only_rms / s.emp > 1.6);  // 2.5 expected: the old ⟨E⟩-only error
  CHECK(s.mean_corr > 0.9);
}

TEST_CASE("ratio_rel_error: negatively correlated, where the numerator's error alone is too small") {
  Lockstep c;
  c.rho = -0.8;
  const ReplicaStats s = replicas(c, kReplicas, kLen, 13);
  MESSAGE("rho = -0.8: estimated " << s.est_rms << ", empirical " << s.emp << ", quadrature " << s.quad_rms
                                   << ", numerator only " << s.num_only_rms);
  CHECK(std::fabs(s.est_rms / s.emp - 1) < tolerance(kReplicas));
  CHECK(s.quad_rms / s.emp < 0.85);      // 0.75 expected
  CHECK(s.num_only_rms / s.emp < 0.62);  // 0.53 expected
  CHECK(s.mean_corr < -0.7);
}

TEST_CASE("ratio_rel_error: a numerator proportional to the denominator has an exact ratio") {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  BatchMean a, d;
  for (int t = 0; t < 5000; ++t) {
    const double x = 1 + 0.3 * g(rng);
    a.add(7 * x);
    d.add(x);
  }
  CHECK(a.error() / a.mean() > 1e-3);
  CHECK(ratio_rel_error(a, d) < 1e-14);
  CHECK(batch_correlation(a, d) == doctest::Approx(1.0).epsilon(1e-12));
}

TEST_CASE("ratio_rel_error and batch_correlation: NaN when there is no paired estimate") {
  BatchMean a, d;
  CHECK(std::isnan(ratio_rel_error(a, d)));  // empty
  CHECK(std::isnan(batch_correlation(a, d)));
  a.add(1);
  d.add(2);
  CHECK(std::isnan(ratio_rel_error(a, d)));  // one batch
  a.add(1.5);
  d.add(2.5);
  CHECK(std::isfinite(ratio_rel_error(a, d)));  // two batches of one
  a.add(1.2);                                   // not in lockstep any more
  CHECK(std::isnan(ratio_rel_error(a, d)));
  CHECK(std::isnan(batch_correlation(a, d)));
  BatchMean z, w;  // numerator with mean 0
  for (double x : {1.0, -1.0, 2.0, -2.0}) {
    z.add(x);
    w.add(1 + x);
  }
  CHECK(std::isnan(ratio_rel_error(z, w)));
  CHECK(std::isnan(ratio_rel_error(w, z)));  // denominator with mean 0
  BatchMean k1, k2;                          // a constant series has no correlation coefficient
  for (double x : {1.0, 2.0, 3.0, 4.0}) {
    k1.add(5);
    k2.add(x);
  }
  CHECK(std::isnan(batch_correlation(k1, k2)));
  CHECK(ratio_rel_error(k1, k2) > 0);
}

TEST_CASE("run: the per-interval dissipation rates average to P_diss, τ_D f's error uses both") {
  Params p;  // the paper's default case, shorter
  p.warmup = 2000;
  p.cycles = 800;
  const RunResult r = run_protocol(p);
  REQUIRE(r.measurement);
  const Measurement& m = *r.measurement;
  // Same unit (J/kg per unit rod mass, the column's total, like E): a per-rod rate would be N times off.
  CAPTURE(r.power_diss);
  CAPTURE(m.power_diss());
  CAPTURE(m.power_diss_err());
  CHECK(m.power_diss_err() > 0);
  CHECK(m.power_diss_err() < 0.05 * r.power_diss);  // the comparison resolves a factor N
  CHECK(std::fabs(m.power_diss() - r.power_diss) < 4 * m.power_diss_err());
  // Closer than that: the intervals cover the window but its last sample interval (1 of 8000).
  CHECK(std::fabs(m.power_diss() - r.power_diss) < 1e-3 * r.power_diss);
  // The ratio of the paired series is τ_D f: the same samples as ⟨E⟩ / P_diss but for the first one (it
  // only opens an interval) and P_diss from intervals instead of the window (1e-3 apart, above): so
  // within 2e-3 relative, far inside the error bar (a few %).
  CHECK(std::fabs(m.mean_energy() / m.power_diss() * p.freq() - r.tau_d_f) < 2e-3 * r.tau_d_f);
  CHECK(r.tau_d_f_err > 0);
  CHECK(r.tau_d_f_err < 0.1 * r.tau_d_f);  // resolving power: the seed-scatter test below leans on it
  const auto j = r.to_json();
  for (const char* k : {"mean_energy_err", "power_diss_err", "tau_d_f_err_energy_only",
                        "energy_diss_batch_correlation", "v_out_of_range_fraction", "v_min", "v_max"}) {
    CAPTURE(k);
    REQUIRE(j.contains(k));
    CHECK(j[k].is_number());
  }
  CHECK(j["params"]["v_pdf_range"].get<double>() == doctest::Approx(kVPdfAutoRange * p.a0_m() * p.omega()));
  // E and the dissipation rate go up and down together here (more energy, more and harder collisions):
  // 0.57 in this short run, 0.96 over the paper's 5000 cycles.
  CHECK(j["energy_diss_batch_correlation"].get<double>() > 0.2);
  CHECK(r.tau_d_f_err < j["tau_d_f_err_energy_only"].get<double>());
}

TEST_CASE("τ_D f's error bar matches the scatter of τ_D f over independent seeds") {
  // The paper's default case and protocol. Over 200 seeds the error bar is 1.07 × the scatter (the
  // batches' dissipation rates carry ΔE/L terms that cancel in the whole window: slightly conservative,
  // 1.23 × in 1000-cycle runs); ⟨E⟩'s error alone is 2.4 × the scatter.
  Params p;
  constexpr int kSeeds = 24;
  double s = 0, s2 = 0, e2 = 0, e2_old = 0;
  for (int k = 0; k < kSeeds; ++k) {
    p.seed = 100 + k;
    const RunResult r = run_protocol(p);
    s += r.tau_d_f;
    s2 += r.tau_d_f * r.tau_d_f;
    e2 += r.tau_d_f_err * r.tau_d_f_err;
    const double old = r.tau_d_f * r.measurement->energy_err() / r.mean_energy;
    e2_old += old * old;
  }
  const double mean = s / kSeeds, sd = std::sqrt((s2 - kSeeds * mean * mean) / (kSeeds - 1));
  const double est = std::sqrt(e2 / kSeeds), old = std::sqrt(e2_old / kSeeds);
  MESSAGE("tau_D f over " << kSeeds << " seeds: sd " << sd << ", rms error bar " << est
                          << " (<E> only: " << old << ")");
  // sd over M seeds: relative standard error 1/sqrt(2(M-1)) = 0.15; allow 4 of them (0.59).
  const double tol = 4 / std::sqrt(2.0 * (kSeeds - 1));
  CHECK(std::fabs(est / sd - 1) < tol);
  // The old error bar is 2.4 × the scatter over 200 seeds: 24 seeds cannot show that against sd at 4
  // standard errors (2.4 × (1 - 0.59) < 1), but the two error bars come from the same runs, so their
  // ratio hardly scatters (2.2 here and over 200 seeds): the old one is more than 1.5 × the right one.
  CHECK(old / est > 1.5);
}

TEST_CASE("velocity PDF: the automatic range holds the default run's velocities") {
  Params p;  // the paper's default case with the paper's protocol (50 000 samples)
  const double aw = p.a0_m() * p.omega();
  CHECK(v_pdf_range(p) == doctest::Approx(kVPdfAutoRange * aw));
  Params q = p;
  q.v_range = 0.02;
  CHECK(v_pdf_range(q) == 0.02);
  q.v_range = 0;
  q.a0 = 0;  // still plate: in units of sqrt(g d)
  CHECK(v_pdf_range(q) == doctest::Approx(kVPdfAutoRange * std::sqrt(q.g() * kD)));

  const RunResult r = run_protocol(p);
  const Measurement& m = *r.measurement;
  const Histogram& h = m.v_hist;
  CHECK(h.lo == doctest::Approx(-kVPdfAutoRange * aw));
  CHECK(h.hi == doctest::Approx(kVPdfAutoRange * aw));
  const double all = static_cast<double>(h.total + h.below + h.above);
  CHECK(all == doctest::Approx(static_cast<double>(p.n) * r.samples));
  MESSAGE("default run: v in [" << m.v_min / aw << ", " << m.v_max / aw << "] A0w, out of range "
                                << m.v_out_of_range_fraction());
  // The measured extent is about −3.5 … +5.0 A0ω, half the range: nothing may fall outside. A bound of
  // 1e-5 (5 of the 500 000 velocities) leaves room for a rare excursion; the old ±4 A0ω cut far more.
  CHECK(m.v_out_of_range_fraction() <= 1e-5);
  CHECK(m.v_min >= h.lo);
  CHECK(m.v_max <= h.hi);
  CHECK(m.v_min < 0);
  CHECK(m.v_max > 0);
  double beyond4 = static_cast<double>(h.below + h.above);
  for (int b = 0; b < h.bins(); ++b)
    if (std::fabs(h.center(b)) > 4 * aw) beyond4 += h.counts[static_cast<std::size_t>(b)];
  MESSAGE("fraction beyond ±4 A0w (the old range): " << beyond4 / all);
  CHECK(beyond4 / all > 1e-4);
  // In a steady state the mean velocity is 0 (to (Δz_cm over the window)/T ≲ 1e-3 A0ω); a cut tail
  // shows as an offset: −0.011 A0ω with the old range over seeds 1–4.
  double s1 = 0, s1_cut = 0, n_cut = 0;
  for (int b = 0; b < h.bins(); ++b) {
    const double c = h.counts[static_cast<std::size_t>(b)], x = h.center(b) / aw;
    s1 += c * x;
    if (std::fabs(x) < 4) s1_cut += c * x, n_cut += c;
  }
  MESSAGE("mean v / A0w: " << s1 / h.total << " (cut at ±4 A0w: " << s1_cut / n_cut << ")");
  CHECK(std::fabs(s1 / h.total) < 0.004);
  const auto j = r.to_json();
  CHECK(j["v_out_of_range_fraction"].get<double>() == m.v_out_of_range_fraction());
  CHECK(j["v_max"].get<double>() == m.v_max);
}
