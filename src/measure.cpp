#include "microbed/measure.hpp"

#include <algorithm>
#include <cmath>

namespace microbed {

void Histogram::add(double x) {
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

Measurement::Measurement(const Params& p, bool keep_sequence, bool keep_series)
    : p_(p), keep_sequence_(keep_sequence), keep_series_(keep_series) {
  r_all = Histogram(0, 1, p.r_bins);
  r_pair = Histogram(0, 1, p.r_bins);
  r_plate = Histogram(0, 1, p.r_bins);
  const double aw = p.a0_m() * p.omega();
  const double vr = p.v_range > 0 ? p.v_range : 4 * (aw > 0 ? aw : std::sqrt(p.g() * kD));
  v_hist = Histogram(-vr, vr, p.v_bins);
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
  }
  const double lam = (z_[n - 1] - (n - 1) * kD) - z_[0];  // z_N* - z_1*
  const double zbar = sum_star / n;
  const double en = e.energy();
  lambda_.add(lam / scale);
  zbar_.add(zbar / scale);
  zcm_.add(sum_z / n / kD);
  energy_.add(en);
  if (keep_series_)
    series.push_back({e.time_cycles(), lam / scale, zbar / scale, sum_z / n / kD, en,
                      static_cast<double>(e.n_resting())});
}

void Measurement::clear() {
  r_all.clear();
  r_pair.clear();
  r_plate.clear();
  v_hist.clear();
  r_sequence.clear();
  r_sequence_truncated = false;
  series.clear();
  n_coll = n_pair = n_plate = n_tc = n_rest = 0;
  sum_r = sum_r_pair = sum_r_plate = 0;
  lambda_.clear();
  zbar_.clear();
  zcm_.clear();
  energy_.clear();
}

double Measurement::lambda() const { return lambda_.mean(); }
double Measurement::lambda_err() const { return lambda_.error(); }
double Measurement::zbar() const { return zbar_.mean(); }
double Measurement::zbar_err() const { return zbar_.error(); }

}  // namespace microbed
