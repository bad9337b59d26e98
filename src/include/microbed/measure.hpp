#pragma once
// Observers of a run: they see every collision and every sample and never change the state.
// Measurement accumulates everything PHYSICS.md §3 defines over a measurement window, with error bars
// from batch means (samples are correlated, so the naive standard error would be too small).
#include <cstdint>
#include <vector>

#include "microbed/engine.hpp"

namespace microbed {

struct Histogram {
  double lo = 0, hi = 1;
  std::vector<double> counts;
  std::uint64_t total = 0, below = 0, above = 0;  // in-range total and out-of-range counts
  Histogram() = default;
  Histogram(double lo_, double hi_, int bins) : lo(lo_), hi(hi_), counts(bins, 0.0) {}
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

 private:
  static constexpr int kBatches = 32;
  std::uint64_t n_ = 0;
  double sum_ = 0;
  std::uint64_t batch_size_ = 1, in_batch_ = 0;
  double batch_sum_ = 0;
  std::vector<double> batches_;
};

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
  // Observables (PHYSICS.md §3), valid after at least one sample.
  double lambda() const;
  double lambda_err() const;
  double zbar() const;
  double zbar_err() const;
  double zcm_d() const { return zcm_.mean(); }
  double mean_energy() const { return energy_.mean(); }
  double energy_err() const { return energy_.error(); }
  std::uint64_t samples() const { return energy_.count(); }

  Histogram r_all, r_pair, r_plate, v_hist;
  std::vector<double> r_sequence;   // r in collision order (when kept)
  bool r_sequence_truncated = false;
  std::vector<SampleRow> series;    // one row per sample (when kept)
  std::uint64_t n_coll = 0, n_pair = 0, n_plate = 0, n_tc = 0, n_rest = 0;
  double sum_r = 0, sum_r_pair = 0, sum_r_plate = 0;
  BatchMean lambda_, zbar_, zcm_, energy_;

 private:
  Params p_;
  bool keep_sequence_, keep_series_;
  std::vector<double> z_, v_;
};

}  // namespace microbed
