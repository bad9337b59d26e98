// Spectra, autocorrelations, the eq. 2 expectation and fits. See analysis.hpp for the conventions.
#include "microbed/analysis.hpp"

#include <fftw3.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <stdexcept>

namespace microbed::analysis {
namespace {

std::mutex& plan_mutex() {
  static std::mutex m;
  return m;
}

// An in-place real-to-complex FFT buffer of length L (2·(L/2+1) doubles).
class RealFft {
 public:
  explicit RealFft(std::size_t len) : len_(len) {
    buf_ = static_cast<double*>(fftw_malloc(sizeof(double) * 2 * (len / 2 + 1)));
    if (!buf_)
      throw std::runtime_error("analysis: out of memory for an FFT of length " + std::to_string(len));
    std::lock_guard<std::mutex> lock(plan_mutex());
    auto* c = reinterpret_cast<fftw_complex*>(buf_);
    fwd_ = fftw_plan_dft_r2c_1d(static_cast<int>(len), buf_, c, FFTW_ESTIMATE);
    inv_ = fftw_plan_dft_c2r_1d(static_cast<int>(len), c, buf_, FFTW_ESTIMATE);
  }
  ~RealFft() {
    std::lock_guard<std::mutex> lock(plan_mutex());
    fftw_destroy_plan(fwd_);
    fftw_destroy_plan(inv_);
    fftw_free(buf_);
  }
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;
  double* real() { return buf_; }
  fftw_complex* complex() { return reinterpret_cast<fftw_complex*>(buf_); }
  std::size_t len() const { return len_; }
  void forward() { fftw_execute(fwd_); }
  void inverse() { fftw_execute(inv_); }

 private:
  std::size_t len_;
  double* buf_ = nullptr;
  fftw_plan fwd_ = nullptr, inv_ = nullptr;
};

void mean_var(const std::vector<double>& x, double& mean, double& var) {
  mean = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  var = 0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= static_cast<double>(x.size());
  // Round-off of the mean leaves a tiny variance for a constant sequence: treat it as zero.
  if (var <= 1e-24 * (mean * mean + 1e-300)) var = 0;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  return v[m];
}

}  // namespace

std::size_t good_fft_size(std::size_t n) {
  if (n <= 1) return 1;
  std::size_t best = std::numeric_limits<std::size_t>::max();
  for (std::size_t a = 1; a < best && a / 2 < n; a *= 2)
    for (std::size_t b = a; b < best && b / 3 < n; b *= 3)
      for (std::size_t c = b; c < best && c / 5 < n; c *= 5)
        for (std::size_t d = c; d < best; d *= 7) {
          if (d >= n) {
            best = std::min(best, d);
            break;
          }
        }
  return best;
}

Autocorrelation autocorrelation(const std::vector<double>& x, std::size_t max_lag) {
  Autocorrelation out;
  out.n = x.size();
  if (x.empty()) return out;
  max_lag = std::min(max_lag, x.size() - 1);
  mean_var(x, out.mean, out.variance);
  out.c.assign(max_lag + 1, 0.0);
  if (!(out.variance > 0)) {
    out.constant = true;
    return out;
  }
  const std::size_t n = x.size();
  RealFft fft(good_fft_size(n + max_lag));
  const std::size_t len = fft.len();
  double* re = fft.real();
  for (std::size_t i = 0; i < n; ++i) re[i] = x[i] - out.mean;
  std::fill(re + n, re + 2 * (len / 2 + 1), 0.0);
  fft.forward();
  fftw_complex* c = fft.complex();
  for (std::size_t j = 0; j < len / 2 + 1; ++j) {
    c[j][0] = c[j][0] * c[j][0] + c[j][1] * c[j][1];
    c[j][1] = 0;
  }
  fft.inverse();  // unnormalised: sum_n δx_n δx_{n+k} · len
  const double c0 = re[0] / static_cast<double>(n);
  for (std::size_t k = 0; k <= max_lag; ++k) out.c[k] = (re[k] / static_cast<double>(n - k)) / c0;
  return out;
}

Spectrum power_spectrum(const std::vector<double>& x, std::size_t segment) {
  Spectrum s;
  s.n = x.size();
  if (x.size() < 4) return s;
  mean_var(x, s.mean, s.variance);
  if (!(s.variance > 0)) s.constant = true;
  const std::size_t n = x.size();
  const bool welch = segment > 0;
  const std::size_t seg = welch ? std::max<std::size_t>(8, std::min(segment, n)) : n;
  const std::size_t len = welch ? seg : good_fft_size(n);
  RealFft fft(len);
  const std::size_t nf = len / 2 + 1;
  std::vector<double> acc(nf, 0.0);
  std::vector<double> w(seg, 1.0);
  if (welch)
    for (std::size_t i = 0; i < seg; ++i)
      w[i] = 0.5 - 0.5 * std::cos(2 * M_PI * static_cast<double>(i) / static_cast<double>(seg));
  double w2 = 0;
  for (double v : w) w2 += v * v;
  const std::size_t step = welch ? std::max<std::size_t>(1, seg / 2) : n;
  std::size_t count = 0;
  for (std::size_t start = 0; start + seg <= n; start += step) {
    double* re = fft.real();
    std::fill(re, re + 2 * nf, 0.0);
    for (std::size_t i = 0; i < seg; ++i) re[i] = (x[start + i] - s.mean) * w[i];
    fft.forward();
    const fftw_complex* c = fft.complex();
    for (std::size_t j = 0; j < nf; ++j) acc[j] += c[j][0] * c[j][0] + c[j][1] * c[j][1];
    ++count;
    if (!welch) break;
  }
  // Parseval: Σ_j |X_j|² (two-sided) = len · Σ_i (x_i w_i)². With Δf = 1/len the density
  // S_j = |X_j|² / Σ_i w_i² (periodogram: w = 1 on the n data points, Σw² = n) gives Σ_j S_j Δf = var.
  const double norm = welch ? 1.0 / w2 : 1.0 / static_cast<double>(n);
  s.segment = len;
  s.segments = count;
  s.freq.reserve(nf - 1);
  s.power.reserve(nf - 1);
  for (std::size_t j = 1; j < nf; ++j) {
    const bool nyquist = (len % 2 == 0) && j == len / 2;
    const double one_sided = nyquist ? 1.0 : 2.0;
    s.freq.push_back(static_cast<double>(j) / static_cast<double>(len));
    s.power.push_back(one_sided * acc[j] / static_cast<double>(count) * norm);
  }
  return s;
}

std::vector<Peak> dominant_periods(const Spectrum& s, int count, double collisions_per_cycle, double min_freq,
                                   int min_separation) {
  std::vector<Peak> peaks;
  const std::size_t m = s.power.size();
  if (m < 3 || s.constant) return peaks;
  const double med = median(s.power);
  std::vector<std::size_t> idx;
  for (std::size_t j = 0; j < m; ++j) {
    if (s.freq[j] < min_freq) continue;
    const double l = j > 0 ? s.power[j - 1] : -1;
    const double r = j + 1 < m ? s.power[j + 1] : -1;
    if (s.power[j] >= l && s.power[j] >= r) idx.push_back(j);
  }
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return s.power[a] > s.power[b]; });
  std::vector<std::size_t> taken;
  for (std::size_t j : idx) {
    if (static_cast<int>(peaks.size()) >= count) break;
    bool near = false;
    for (std::size_t t : taken)
      if ((j > t ? j - t : t - j) < static_cast<std::size_t>(std::max(1, min_separation))) near = true;
    if (near) continue;
    taken.push_back(j);
    Peak p;
    // Parabolic interpolation of the peak position on the three bins around it.
    double f = s.freq[j];
    if (j > 0 && j + 1 < m) {
      const double a = s.power[j - 1], b = s.power[j], c = s.power[j + 1];
      const double den = a - 2 * b + c;
      if (den < 0) {
        const double d = 0.5 * (a - c) / den;
        if (std::abs(d) <= 1) f = s.freq[j] + d * (s.freq[j + 1] - s.freq[j]);
      }
    }
    p.freq = f;
    p.period_collisions = f > 0 ? 1.0 / f : 0;
    p.period_cycles = collisions_per_cycle > 0 ? p.period_collisions / collisions_per_cycle : 0;
    p.power = s.power[j];
    p.prominence = med > 0 ? s.power[j] / med : 0;
    peaks.push_back(p);
  }
  return peaks;
}

double peak_to_median(const Spectrum& s, double min_freq) {
  std::vector<double> v;
  double mx = 0;
  for (std::size_t j = 0; j < s.power.size(); ++j)
    if (s.freq[j] >= min_freq) {
      v.push_back(s.power[j]);
      mx = std::max(mx, s.power[j]);
    }
  const double med = median(v);
  return med > 0 ? mx / med : 0;
}

Spectrum log_binned(const Spectrum& s, int bins) {
  Spectrum out = s;
  out.freq.clear();
  out.power.clear();
  if (s.freq.empty() || bins <= 0) return out;
  const double lo = std::log(s.freq.front()), hi = std::log(s.freq.back());
  const double w = (hi - lo) / bins;
  std::vector<double> sf(bins, 0), sp(bins, 0);
  std::vector<int> cnt(bins, 0);
  for (std::size_t j = 0; j < s.freq.size(); ++j) {
    int b = w > 0 ? static_cast<int>((std::log(s.freq[j]) - lo) / w) : 0;
    b = std::clamp(b, 0, bins - 1);
    sf[b] += s.freq[j];
    sp[b] += s.power[j];
    ++cnt[b];
  }
  for (int b = 0; b < bins; ++b)
    if (cnt[b]) {
      out.freq.push_back(sf[b] / cnt[b]);
      out.power.push_back(sp[b] / cnt[b]);
    }
  return out;
}

// ---------------------------------------------------------------------------------------------
Expectation integrate_against_pdf(const Table1D& f, const std::vector<double>& edges,
                                  const std::vector<double>& density, double tail_from) {
  const std::size_t m = f.x.size();
  if (m == 0 || f.y.size() != m)
    throw std::invalid_argument("integrate_against_pdf: empty or mismatched table");
  for (std::size_t j = 1; j < m; ++j)
    if (!(f.x[j] > f.x[j - 1]))
      throw std::invalid_argument("integrate_against_pdf: nodes must increase strictly");
  if (edges.size() != density.size() + 1)
    throw std::invalid_argument("integrate_against_pdf: need k+1 edges for k densities");
  Expectation e;
  e.weights.assign(m, 0.0);
  e.tail_from = (tail_from >= 0 && std::isfinite(tail_from)) ? tail_from : (m >= 2 ? f.x[m - 2] : f.x[0]);
  std::vector<double> tail_w(m, 0.0);
  // Add p·∫_s^t L(r) dr to weights (and to tail_w for the part at r >= tail_from).
  auto add_segment = [&](double s, double t, double p, std::vector<double>& w) {
    if (!(t > s) || p == 0) return;
    if (t <= f.x.front()) {
      w[0] += p * (t - s);
      return;
    }
    if (s >= f.x.back()) {
      w[m - 1] += p * (t - s);
      return;
    }
    if (s < f.x.front()) {
      w[0] += p * (f.x.front() - s);
      s = f.x.front();
    }
    if (t > f.x.back()) {
      w[m - 1] += p * (t - f.x.back());
      t = f.x.back();
    }
    // Node interval containing s.
    std::size_t j = static_cast<std::size_t>(std::upper_bound(f.x.begin(), f.x.end(), s) - f.x.begin());
    j = j == 0 ? 0 : j - 1;
    while (s < t && j + 1 < m) {
      const double a = f.x[j], b = f.x[j + 1], h = b - a;
      const double tt = std::min(t, b);
      w[j] += p * ((b - s) * (b - s) - (b - tt) * (b - tt)) / (2 * h);
      w[j + 1] += p * ((tt - a) * (tt - a) - (s - a) * (s - a)) / (2 * h);
      s = tt;
      ++j;
    }
  };
  for (std::size_t b = 0; b < density.size(); ++b) {
    const double lo = edges[b], hi = edges[b + 1], p = density[b];
    if (!(hi > lo)) continue;
    e.mass += p * (hi - lo);
    if (hi > f.x.back()) e.above_mass += p * (hi - std::max(lo, f.x.back()));
    if (lo < f.x.front()) e.below_mass += p * (std::min(hi, f.x.front()) - lo);
    if (hi > e.tail_from) e.tail_mass += p * (hi - std::max(lo, e.tail_from));
    add_segment(lo, hi, p, e.weights);
    if (hi > e.tail_from) add_segment(std::max(lo, e.tail_from), hi, p, tail_w);
    if (hi > f.x.back()) e.above_contribution += p * (hi - std::max(lo, f.x.back())) * f.y[m - 1];
  }
  double var = 0;
  for (std::size_t j = 0; j < m; ++j) {
    e.value += e.weights[j] * f.y[j];
    e.tail_contribution += tail_w[j] * f.y[j];
    if (f.yerr.size() == m) var += e.weights[j] * e.weights[j] * f.yerr[j] * f.yerr[j];
  }
  e.error = std::sqrt(var);
  return e;
}

Table1D coarsened(const Table1D& f) {
  Table1D c;
  const std::size_t m = f.x.size();
  for (std::size_t j = 0; j < m; ++j) {
    if (j != 0 && j != m - 1 && j % 2 == 1) continue;
    c.x.push_back(f.x[j]);
    c.y.push_back(f.y[j]);
    if (f.yerr.size() == m) c.yerr.push_back(f.yerr[j]);
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
LinearFit fit_line(const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& yerr) {
  LinearFit fit;
  const std::size_t n = std::min(x.size(), y.size());
  const bool weighted =
      yerr.size() == n && std::all_of(yerr.begin(), yerr.end(), [](double e) { return e > 0; });
  if (n < 2) return fit;
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd b(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weighted ? 1.0 / yerr[i] : 1.0;
    a(static_cast<Eigen::Index>(i), 0) = w;
    a(static_cast<Eigen::Index>(i), 1) = w * x[i];
    b(static_cast<Eigen::Index>(i)) = w * y[i];
  }
  const Eigen::Matrix2d ata = a.transpose() * a;
  if (std::abs(ata.determinant()) < 1e-300) return fit;
  const Eigen::Vector2d sol = a.colPivHouseholderQr().solve(b);
  fit.intercept = sol(0);
  fit.slope = sol(1);
  fit.chi2 = (a * sol - b).squaredNorm();
  fit.dof = static_cast<int>(n) - 2;
  Eigen::Matrix2d cov = ata.inverse();
  // Without given errors, scale the covariance by the residual variance.
  if (!weighted) cov *= fit.dof > 0 ? fit.chi2 / fit.dof : 0.0;
  fit.intercept_err = std::sqrt(std::max(0.0, cov(0, 0)));
  fit.slope_err = std::sqrt(std::max(0.0, cov(1, 1)));
  fit.ok = true;
  return fit;
}

LinearFit fit_power_law(const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& yerr) {
  std::vector<double> lx, ly, le;
  const bool has_err = yerr.size() == y.size();
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (!(x[i] > 0) || !(y[i] > 0)) continue;
    lx.push_back(std::log(x[i]));
    ly.push_back(std::log(y[i]));
    if (has_err) le.push_back(yerr[i] / y[i]);
  }
  return fit_line(lx, ly, le);
}

MeanErr mean_err(const std::vector<double>& v) {
  MeanErr m;
  m.n = static_cast<int>(v.size());
  if (v.empty()) return m;
  m.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  if (v.size() >= 2) {
    double s = 0;
    for (double x : v) s += (x - m.mean) * (x - m.mean);
    m.err = std::sqrt(s / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  }
  return m;
}

}  // namespace microbed::analysis
