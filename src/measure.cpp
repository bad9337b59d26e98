#include "microbed/measure.hpp"

#include <algorithm>
#include <cmath>

namespace microbed {

void Histogram::double_range() {
  const int n = bins();
  std::vector<double> c(counts.size(), 0.0);
  for (int b = 0; b < n; ++b)
    c[static_cast<std::size_t>(n / 4 + b / 2)] += counts[static_cast<std::size_t>(b)];
  counts = std::move(c);
  const double mid = 0.5 * (lo + hi), half = hi - lo;
  lo = mid - half;
  hi = mid + half;
  ++growth;
}

void Histogram::add(double x) {
  if (growing && std::isfinite(x))
    while ((x < lo || x > hi) && growth < kMaxGrowth) double_range();
  if (!(x >= lo)) {
    ++below;
    return;
  }
  if (x > hi) {
    ++above;
    return;
  }
  int b = static_cast<int>((x - lo) / (hi - lo) * bins());
  if (b >= bins()) b = bins() - 1;  // x == hi belongs to the last bin
  counts[b] += 1;
  ++total;
}

double Histogram::density(int b) const {
  const double all = static_cast<double>(total + below + above);
  return all > 0 ? counts[b] / (all * width()) : 0.0;
}

void Histogram::clear() {
  std::fill(counts.begin(), counts.end(), 0.0);
  total = below = above = 0;
}

void BatchMean::add(double x) {
  ++n_;
  sum_ += x;
  batch_sum_ += x;
  if (++in_batch_ == batch_size_) {
    batches_.push_back(batch_sum_ / static_cast<double>(batch_size_));
    batch_sum_ = 0;
    in_batch_ = 0;
    if (batches_.size() == 2 * kBatches) {
      for (int i = 0; i < kBatches; ++i) batches_[i] = 0.5 * (batches_[2 * i] + batches_[2 * i + 1]);
      batches_.resize(kBatches);
      batch_size_ *= 2;
    }
  }
}

double BatchMean::error() const {
  const size_t nb = batches_.size();
  if (nb < 2) return 0.0;
  double m = 0;
  for (double b : batches_) m += b;
  m /= static_cast<double>(nb);
  double s2 = 0;
  for (double b : batches_) s2 += (b - m) * (b - m);
  s2 /= static_cast<double>(nb - 1);
  return std::sqrt(s2 / static_cast<double>(nb));
}

namespace {
// Paired batch means of two series added in lockstep, or false when they do not share their batches.
bool paired(const BatchMean& a, const BatchMean& b) {
  return a.count() == b.count() && a.batch_size() == b.batch_size() &&
         a.batches().size() == b.batches().size() && a.batches().size() >= 2;
}
double mean_of(const std::vector<double>& x) {
  double m = 0;
  for (double v : x) m += v;
  return m / static_cast<double>(x.size());
}
}  // namespace

double ratio_rel_error(const BatchMean& num, const BatchMean& den) {
  if (!paired(num, den)) return std::nan("");
  const auto& a = num.batches();
  const auto& d = den.batches();
  const double ma = mean_of(a), md = mean_of(d);
  if (ma == 0 || md == 0) return std::nan("");
  const double R = ma / md;
  const std::size_t nb = a.size();
  double s2 = 0;  // the residuals u_b = a_b − R d_b have mean 0 exactly
  for (std::size_t b = 0; b < nb; ++b) s2 += (a[b] - R * d[b]) * (a[b] - R * d[b]);
  s2 /= static_cast<double>(nb - 1);
  return std::sqrt(s2 / static_cast<double>(nb)) / std::fabs(ma);
}

double correlation_error_factor(double batch_len, double tau) {
  if (!(tau > 0) || !(batch_len > 0)) return 1.0;
  const double x = batch_len / tau;
  // 1 - (1 - e^{-x})/x, by its series for small x (no cancellation): x/2 - x²/6 + x³/24 - ...
  const double f = x < 1e-3 ? x / 2 - x * x / 6 + x * x * x / 24 : 1 - (-std::expm1(-x)) / x;
  return 1 / std::sqrt(f);
}

double batch_correlation(const BatchMean& x, const BatchMean& y) {
  if (!paired(x, y)) return std::nan("");
  const auto& a = x.batches();
  const auto& b = y.batches();
  const double ma = mean_of(a), mb = mean_of(b);
  double saa = 0, sbb = 0, sab = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
    sab += (a[i] - ma) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : std::nan("");
}

double v_pdf_range(const Params& p) {
  if (p.v_range > 0) return p.v_range;
  const double aw = p.a0_m() * p.omega();
  return kVPdfAutoRange * (aw > 0 ? aw : std::sqrt(p.g() * kD));
}

Measurement::Measurement(const Params& p, bool keep_sequence, bool keep_series)
    : p_(p), keep_sequence_(keep_sequence), keep_series_(keep_series) {
  r_all = Histogram(0, 1, p.r_bins);
  r_pair = Histogram(0, 1, p.r_bins);
  r_plate = Histogram(0, 1, p.r_bins);
  reset_v_hist();
}

void Measurement::reset_v_hist() {
  const double vr = v_pdf_range(p_);
  v_hist = Histogram(-vr, vr, p_.v_bins);
  v_hist.set_growing(p_.v_range == 0);  // the automatic range widens as needed; a range the user set is kept
}

void Measurement::on_collision(const Collision& c) {
  ++n_coll;
  if (c.tc_elastic) ++n_tc;
  if (c.rested) {  // a landing into resting contact: not a bounce, kept out of the r statistics
    ++n_rest;
    return;
  }
  r_all.add(c.r);
  sum_r += c.r;
  if (c.kind == EventKind::Plate) {
    ++n_plate;
    r_plate.add(c.r);
    sum_r_plate += c.r;
  } else {
    ++n_pair;
    r_pair.add(c.r);
    sum_r_pair += c.r;
  }
  if (keep_sequence_) {
    if (r_sequence.size() < p_.max_r_sequence)
      r_sequence.push_back(c.r);
    else
      r_sequence_truncated = true;
  }
}

void Measurement::sample(const Engine& e) {
  e.state(z_, v_);
  const int n = static_cast<int>(z_.size());
  const double scale = p_.a0 > 0 ? p_.a0_gamma() : kD * p_.gamma;
  double sum_star = 0, sum_z = 0;
  for (int i = 0; i < n; ++i) {
    sum_star += z_[i] - i * kD - 0.5 * kD;
    sum_z += z_[i];
    v_hist.add(v_[i]);
    v_min = std::min(v_min, v_[i]);
    v_max = std::max(v_max, v_[i]);
  }
  const double lam = (z_[n - 1] - (n - 1) * kD) - z_[0];  // z_N* - z_1*
  const double zbar = sum_star / n;
  const double en = e.energy();
  lambda_.add(lam / scale);
  zbar_.add(zbar / scale);
  zcm_.add(sum_z / n / kD);
  energy_.add(en);
  // Dissipation rate over the interval since the previous sample, from the engine's cumulative counters
  // (the same D as run_protocol's P_diss, J/kg per unit rod mass for the whole column, like E). The first
  // sample after construction or clear() only opens an interval. Callers reset the engine's counters
  // before the first sample or together with clear(); a drop of D is taken as such a reset and only
  // opens a new interval.
  const Counters& c = e.counters();
  const double d = c.d_pair + c.d_plate, t = e.time_s();
  if (have_prev_ && d >= prev_d_ && t > prev_t_) {
    diss_.add((d - prev_d_) / (t - prev_t_));
    energy_paired_.add(en);
  }
  have_prev_ = true;
  prev_d_ = d;
  prev_t_ = t;
  if (keep_series_)
    series.push_back(
        {e.time_cycles(), lam / scale, zbar / scale, sum_z / n / kD, en, static_cast<double>(e.n_resting())});
}

void Measurement::clear() {
  r_all.clear();
  r_pair.clear();
  r_plate.clear();
  reset_v_hist();
  r_sequence.clear();
  r_sequence_truncated = false;
  series.clear();
  n_coll = n_pair = n_plate = n_tc = n_rest = 0;
  sum_r = sum_r_pair = sum_r_plate = 0;
  lambda_.clear();
  zbar_.clear();
  zcm_.clear();
  energy_.clear();
  diss_.clear();
  energy_paired_.clear();
  v_min = std::numeric_limits<double>::infinity();
  v_max = -std::numeric_limits<double>::infinity();
  have_prev_ = false;
}

double Measurement::v_out_of_range_fraction() const {
  const double all = static_cast<double>(v_hist.total + v_hist.below + v_hist.above);
  return all > 0 ? static_cast<double>(v_hist.below + v_hist.above) / all : 0.0;
}

double Measurement::lambda() const {
  return lambda_.mean();
}
double Measurement::lambda_err() const {
  return lambda_.error();
}
double Measurement::zbar() const {
  return zbar_.mean();
}
double Measurement::zbar_err() const {
  return zbar_.error();
}

}  // namespace microbed
