#pragma once
// Analysis of runs for the paper's study (docs/PHYSICS.md §6): autocorrelation and power spectrum of the
// sequence of restitution coefficients (FFTW, O(n log n), zero-padded), dominant periods, the CRC
// expectation of paper eq. 2 (λ_exp = ∫ λ_c(r) P_vd(r) dr) with its error, tail and grid-refinement
// diagnostics, and least-squares fits (Eigen).
//
// Conventions
// - Frequencies are in cycles per collision (the "time" of the r sequence is the collision index);
//   a period of p collisions is p / (collisions per plate cycle) plate cycles.
// - C(k) = <δr_n δr_{n+k}> / <δr²>, averaged over the n−k available pairs (so C(0) = 1).
// - The one-sided power spectral density S(f) is normalised so that Σ_j S(f_j) Δf = variance of the
//   sequence (Parseval), with Δf = 1/segment. Welch's method (Hann window, 50% overlap) when a segment
//   length is given; the whole sequence zero-padded to an FFT-friendly length otherwise.
// - FFTW plans are created under a global mutex (planning is not thread-safe); execution is.
#include <cstddef>
#include <string>
#include <vector>

namespace microbed::analysis {

// ---------------------------------------------------------------------------------------------
// Sequences
struct Autocorrelation {
  std::vector<double> c;  // C(0..max_lag); all zero when the variance is zero
  double mean = 0, variance = 0;
  std::size_t n = 0;
  bool constant = false;  // variance zero (e.g. a CRC sequence without TC-elastic collisions)
};
// Autocorrelation of x up to max_lag (clamped to n−1), via one zero-padded real FFT of length
// >= n + max_lag (so no circular wrap-around).
Autocorrelation autocorrelation(const std::vector<double>& x, std::size_t max_lag);

struct Spectrum {
  std::vector<double> freq;   // cycles per collision, (0, 0.5]  (the f = 0 bin is dropped)
  std::vector<double> power;  // one-sided PSD, Σ power·Δf = variance
  std::size_t segment = 0;    // FFT length per segment
  std::size_t segments = 0;   // segments averaged (1 = periodogram)
  double variance = 0, mean = 0;
  std::size_t n = 0;
  bool constant = false;
};
// segment == 0: periodogram of the whole sequence, zero-padded to an FFT-friendly length >= n.
// segment > 0: Welch average of Hann-windowed segments of that length (clamped to n), 50% overlap.
Spectrum power_spectrum(const std::vector<double>& x, std::size_t segment = 0);

// Smallest 2^a 3^b 5^c 7^d >= n (an FFT-friendly length).
std::size_t good_fft_size(std::size_t n);

struct Peak {
  double freq = 0;               // cycles per collision
  double period_collisions = 0;  // 1 / freq
  double period_cycles = 0;      // period_collisions / collisions_per_cycle (0 if unknown)
  double power = 0;
  double prominence = 0;  // power / median power of the spectrum (white noise: ~1)
};
// The `count` highest local maxima of the spectrum with freq >= min_freq, strongest first. Peaks
// closer than `min_separation` bins to a stronger one are skipped (they are the same peak).
std::vector<Peak> dominant_periods(const Spectrum& s, int count, double collisions_per_cycle,
                                   double min_freq = 0, int min_separation = 3);
// max power / median power: ~ a few for white noise, large for a periodic sequence.
double peak_to_median(const Spectrum& s, double min_freq = 0);
// Average the spectrum into `bins` logarithmically spaced frequency bins (for files and plots).
Spectrum log_binned(const Spectrum& s, int bins);

// ---------------------------------------------------------------------------------------------
// Paper eq. 2: expectation of a CRC observable over a PDF of r.
struct Table1D {
  std::vector<double> x, y, yerr;  // nodes (strictly increasing), values, errors (may be empty)
};
struct Expectation {
  double value = 0, error = 0;    // ∫ f(r) P(r) dr (f linearly interpolated), error from yerr
  double mass = 0;                // ∫ P dr over the PDF (1 for a normalised PDF)
  double below_mass = 0;          // P mass below the first node (f clamped to its first value)
  double above_mass = 0;          // P mass above the last node (f clamped to its last value)
  double above_contribution = 0;  // the part of `value` from r above the last node
  double tail_from = 0;           // threshold r_t of the reported tail
  double tail_mass = 0;           // P mass at r >= r_t
  double tail_contribution = 0;   // the part of `value` from r >= r_t
  std::vector<double> weights;    // value = Σ weights[j] · y[j]
};
// Exact integral of the piecewise-linear interpolant of f against the piecewise-constant PDF given
// by bin edges (k+1) and densities (k). Outside [x.front(), x.back()] f is held constant, and what
// that part contributes is reported (below_*, above_*). tail_from: threshold of the reported r → 1
// tail (NaN/negative: the second-to-last node).
Expectation integrate_against_pdf(const Table1D& f, const std::vector<double>& edges,
                                  const std::vector<double>& density, double tail_from = -1);
// The same with every other interior node dropped (first and last kept): the grid-refinement check
// is value(full) − value(coarse).
Table1D coarsened(const Table1D& f);

// ---------------------------------------------------------------------------------------------
// Fits (Eigen, weighted least squares; weights 1/yerr² when yerr is given and positive).
struct LinearFit {
  double slope = 0, intercept = 0, slope_err = 0, intercept_err = 0;
  double chi2 = 0;  // Σ ((y − fit)/σ)² (σ = 1 without errors)
  int dof = 0;
  bool ok = false;
};
LinearFit fit_line(const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& yerr = {});
// y = A x^b by a line through (ln x, ln y); points with x <= 0 or y <= 0 are skipped. slope = b,
// intercept = ln A.
LinearFit fit_power_law(const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& yerr = {});

// Mean and standard error over independent values (e.g. seeds); error 0 for fewer than two.
struct MeanErr {
  double mean = 0, err = 0;
  int n = 0;
};
MeanErr mean_err(const std::vector<double>& v);

}  // namespace microbed::analysis
