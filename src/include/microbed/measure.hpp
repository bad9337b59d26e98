#pragma once
// Observers of a run: they see every collision and every sample and never change the state.
// Measurement accumulates everything docs/PHYSICS.md §6 defines over a measurement window, with error bars
// from batch means (samples are correlated, so the naive standard error would be too small).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "microbed/engine.hpp"

namespace microbed {

struct Histogram {
  double lo = 0, hi = 1;
  std::vector<double> counts;
  std::uint64_t total = 0, below = 0, above = 0;  // in-range total and out-of-range counts
  // A growing histogram (set_growing): a value outside the range doubles it about its centre, merging
  // neighbouring bins in pairs (the bin count stays, the bins widen), as often as needed up to kMaxGrowth
  // doublings; nothing is lost. Needs a bin count divisible by 4 (the old bins fill the middle half).
  static constexpr int kMaxGrowth = 16;
  bool growing = false;
  int growth = 0;  // doublings so far
  Histogram() = default;
  Histogram(double lo_, double hi_, int bins) : lo(lo_), hi(hi_), counts(bins, 0.0) {}
  bool set_growing(bool on) { return growing = on && bins() % 4 == 0 && bins() > 0; }
  void double_range();  // one doubling (study::widen does the same to a stored PDF)
  void add(double x);
  int bins() const { return static_cast<int>(counts.size()); }
  double width() const { return (hi - lo) / bins(); }
  double center(int b) const { return lo + (b + 0.5) * width(); }
  // Normalised to unit area over the range (density); 0 when empty.
  double density(int b) const;
  void clear();
};

// Running mean with a batch-means error estimate (fixed number of batches that double in size).
class BatchMean {
 public:
  void add(double x);
  std::uint64_t count() const { return n_; }
  double mean() const { return n_ ? sum_ / static_cast<double>(n_) : 0.0; }
  double error() const;  // standard error of the mean from batch means
  void clear() { *this = BatchMean{}; }
  // The completed batches (their means) and their common size; a partial last batch is not included.
  const std::vector<double>& batches() const { return batches_; }
  std::uint64_t batch_size() const { return batch_size_; }
  void save(ckpt::Writer& w) const;  // checkpoints (checkpoint.cpp)
  void load(ckpt::Reader& r);

 private:
  static constexpr int kBatches = 32;
  std::uint64_t n_ = 0;
  double sum_ = 0;
  std::uint64_t batch_size_ = 1, in_batch_ = 0;
  double batch_sum_ = 0;
  std::vector<double> batches_;
};

// Relative standard error of the ratio mean(num) / mean(den) of two series added in lockstep (same
// count, hence the same batches), from the batch means of the linearised residual u_b = num_b − R den_b
// (R = mean of num_b / mean of den_b): var(R)/R² = var(u_b) / (n_b · mean(num_b)²). This keeps the
// correlation of numerator and denominator between batches (adding the two relative errors in quadrature
// would ignore it: too large when they move together, too small when they move oppositely). First order
// in the relative errors (good while they are ≲ 0.1; for a denominator known to ±50 % it is only a rough
// size). NaN when the two do not share their batches, there are fewer than 2 batches or a mean is 0.
// Checked against the scatter over synthetic replicas and over seeds in tests/core_measure_ratio.cpp; for
// τ_D it is slightly conservative (the batches' dissipation rates hold ΔE/L terms that cancel in the
// window: 1.07× the seed scatter at the paper's 5000 cycles, 1.23× at 1000; docs/REPRODUCTION.md).
double ratio_rel_error(const BatchMean& num, const BatchMean& den);
// How much too small a batch-means error is when the series stays correlated for a time tau, batches
// having length batch_len (same unit): for an exponential autocorrelation e^{-t/tau}, the batches'
// scatter captures the fraction f = 1 - (tau/L)(1 - e^{-L/tau}) of the variance of the mean, and the
// error is too small by 1/sqrt(f) (1 for tau = 0; sqrt(2 tau / L) for L << tau). With tau = τ_D f this
// is the run's estimate for λ, Z̄ and ⟨E⟩ (JSON error_correlation_factor): checked against the seed
// scatter of 64 seeds, N = 10, CRC at 1e-4 g, Γ = 10 (docs/REPRODUCTION.md, "Per-run error"). Not for
// τ_D f's paired error, which in short runs is too large instead (the batches' ΔE/L terms).
double correlation_error_factor(double batch_len, double tau);
// Correlation coefficient of the batch means of two series added in lockstep (NaN as above).
double batch_correlation(const BatchMean& a, const BatchMean& b);

// Velocity PDF: the automatic range (Params::v_range = 0) starts at ±kVPdfAutoRange A0ω (±kVPdfAutoRange
// sqrt(g d) on a still plate) and doubles as often as needed to hold every sampled velocity (JSON
// v_pdf_range_used; the bins widen), so no velocity is ever cut. A range set with --v-range stays fixed and
// Measurement::v_out_of_range_fraction (JSON v_out_of_range_fraction, v_min, v_max) says what fell outside.
// The measured extremes that set the starting range: docs/PHYSICS.md, "Observables".
inline constexpr double kVPdfAutoRange = 10.0;
// Half-width of the velocity PDF's range actually used, m/s.
double v_pdf_range(const Params& p);

struct SampleRow {
  double t_cycles, lambda_inst, zbar_inst, zcm_d, energy, n_resting;
};

class Measurement : public CollisionObserver {
 public:
  explicit Measurement(const Params& p, bool keep_sequence = false, bool keep_series = false);
  void on_collision(const Collision& c) override;
  // Take a sample of the engine's current state (call at sample times).
  void sample(const Engine& e);
  void clear();

  const Params& params() const { return p_; }
  // Observables (docs/PHYSICS.md §6), valid after at least one sample.
  double lambda() const;
  double lambda_err() const;
  double zbar() const;
  double zbar_err() const;
  double zcm_d() const { return zcm_.mean(); }
  double mean_energy() const { return energy_.mean(); }
  double energy_err() const { return energy_.error(); }
  std::uint64_t samples() const { return energy_.count(); }
  // Dissipated power from the sample intervals (W/kg; each interval between two samples is one value of
  // the rate D/Δt, paired with the energy at the interval's end) and its batch-means error.
  double power_diss() const { return diss_.mean(); }
  double power_diss_err() const { return diss_.error(); }
  // Relative error of τ_D = ⟨E⟩ / P_diss from the paired batches (ratio_rel_error), and the correlation
  // of ⟨E⟩ and P_diss between batches.
  double tau_rel_err() const { return ratio_rel_error(energy_paired_, diss_); }
  // ⟨E⟩'s relative error alone (P_diss taken as exact; NaN when ⟨E⟩ = 0), and the relative error reported
  // for τ_D f: tau_rel_err(), or ⟨E⟩'s alone while there are too few batches for the paired estimate.
  double energy_rel_err() const {
    return mean_energy() != 0 ? energy_err() / std::fabs(mean_energy())
                              : std::numeric_limits<double>::quiet_NaN();
  }
  double tau_rel_err_or_energy() const {
    const double rel = tau_rel_err();
    return std::isfinite(rel) ? rel : energy_rel_err();
  }
  double energy_diss_correlation() const { return batch_correlation(energy_paired_, diss_); }
  // Length of the batches behind the error bars (cycles), and how many times λ's and Z̄'s error bars are
  // probably too small if the column's state stays correlated over τ_D f (correlation_error_factor; 1 while
  // there are fewer than 2 batches or τ_D f is not finite).
  double batch_cycles() const {
    return static_cast<double>(energy_.batch_size()) / std::max(p_.samples_per_cycle, 1);
  }
  double error_correlation_factor(double tau_d_f) const {
    return error_correlation_known(tau_d_f) ? correlation_error_factor(batch_cycles(), tau_d_f) : 1.0;
  }
  // Whether that factor is an estimate (2 batches or more and τ_D f finite) rather than the 1 of "unknown".
  bool error_correlation_known(double tau_d_f) const {
    return std::isfinite(tau_d_f) && energy_.batches().size() >= 2;
  }
  // Fraction of the velocity samples outside the PDF's range (the extremes seen are v_min, v_max, m/s).
  double v_out_of_range_fraction() const;
  bool keeps_sequence() const { return keep_sequence_; }
  bool keeps_series() const { return keep_series_; }
  // Checkpoints (checkpoint.cpp): every accumulator, the kept r sequence and series, the open interval.
  void save_state(ckpt::Writer& w) const;
  void load_state(ckpt::Reader& r);

  Histogram r_all, r_pair, r_plate, v_hist;
  std::vector<double> r_sequence;  // r in collision order (when kept)
  bool r_sequence_truncated = false;
  std::vector<SampleRow> series;  // one row per sample (when kept)
  std::uint64_t n_coll = 0, n_pair = 0, n_plate = 0, n_tc = 0, n_rest = 0;
  double sum_r = 0, sum_r_pair = 0, sum_r_plate = 0;
  BatchMean lambda_, zbar_, zcm_, energy_;
  BatchMean diss_, energy_paired_;  // rate D/Δt per sample interval, and E at the interval's end
  // Lowest and highest velocity sampled (m/s; ±infinity before the first sample).
  double v_min = std::numeric_limits<double>::infinity(), v_max = -std::numeric_limits<double>::infinity();

 private:
  void reset_v_hist();  // empty, over the initial range (v_pdf_range), growing when that is automatic
  Params p_;
  bool keep_sequence_, keep_series_;
  std::vector<double> z_, v_;
  bool have_prev_ = false;          // a previous sample exists (for the dissipation of the interval)
  double prev_d_ = 0, prev_t_ = 0;  // engine's cumulative dissipation (J/kg) and time (s) at it
};

}  // namespace microbed
