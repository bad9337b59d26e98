#pragma once
// The typed study record: what a finished sweep point means to the study code (figures, map), with
// JSON only at the disk boundary. run_sweep keeps and caches records as JSON (sweep.hpp: the record
// format, the cache files and their hashes are defined there and do not change); the study reads each
// record once through PointRecord::from_json and from then on uses typed fields only.
//
// Contract of the conversions:
//   - from_json accepts any record written by run_sweep (point_record, run_point, map_point, the
//     figures' spectrum runner) and partial ones (tests, old files): a number that is missing, null or
//     not a number reads as NaN (counts as 0, texts as empty, flags as false); a missing "pdf" or
//     "spectrum" reads as absent. It never throws on a well-formed JSON object.
//   - to_json writes the same keys and value types as the record writers for the fields PointRecord
//     holds (NaN as null), so from_json(to_json(r)) == r field for field. It is NOT a full cache file:
//     the record's other result fields (params, ledger errors, ...) are not kept.
#include <cmath>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "microbed/measure.hpp"

namespace microbed::study {

// A PDF as stored in a record: {"lo","hi","bins","total","below","above","first","density":[...]}, only
// the bins from the first to the last non-empty one stored ("first" = index of the first stored bin).
// A HistView holds every bin.
struct HistView {
  double lo = 0, hi = 1;
  int bins = 0;
  std::uint64_t total = 0, below = 0, above = 0;
  std::vector<double> density;  // all bins, unit area over [lo, hi] (counting out-of-range values)
  double width() const { return bins ? (hi - lo) / bins : 0; }
  double edge(int b) const { return lo + b * width(); }
  static HistView of(const Histogram& h);  // the densities of h
  static HistView from_json(const nlohmann::json& j);
  nlohmann::json to_json() const;  // the stored form above (empty bins trimmed)
  bool operator==(const HistView&) const = default;
};

// A quantity measured with an error bar (the run's batch-means error).
struct Measured {
  double value = NAN, err = NAN;
};

// The numbers of RunResult::to_json() the study uses (same names there; `warnings` as texts).
struct Observables {
  Measured lambda, zbar, tau_d_f;
  double mean_r = NAN, tc_elastic_fraction = NAN, contact_time_fraction = NAN,
         guard_dissipation_fraction = NAN, wall_s = NAN;
  std::uint64_t collisions = 0, warmup_collisions = 0;
  std::vector<std::string> warnings;
  static Observables from_json(const nlohmann::json& result);
  nlohmann::json to_json() const;
};

// One dominant period of a spectrum (analysis::dominant_periods).
struct SpectrumPeak {
  double freq = NAN, period_collisions = NAN, period_cycles = NAN, power = NAN, prominence = NAN;
  static SpectrumPeak from_json(const nlohmann::json& j);
  nlohmann::json to_json() const;
};
// The spectrum and autocorrelation of a run's r sequence (figures' spectrum runs, record key
// "spectrum"): the log-binned PSD, the ACF up to lag 2000, the dominant peaks and scalar summaries.
struct SpectrumRecord {
  std::uint64_t n = 0, segment = 0, segments = 0;  // sequence length, FFT segment length and count
  bool truncated = false, constant = false;
  double mean = NAN, variance = NAN, collisions_per_cycle = NAN, peak_to_median = NAN;
  double low_freq_exponent = NAN, low_freq_exponent_err = NAN;  // PSD ∝ f^b for f < 0.01 per collision
  double integrated_correlation_collisions = NAN;               // 1 + 2 Σ C(k)
  std::vector<double> freq, power, acf;
  std::vector<SpectrumPeak> peaks;  // strongest first
  static SpectrumRecord from_json(const nlohmann::json& j);
  nlohmann::json to_json() const;
};

// A finished sweep point. `grid` holds the point's grid coordinates as option texts (option name ->
// text, e.g. "g-scale" -> "1e-4"): the axes of a grid are arbitrary run options, so their values stay
// the texts the point was made from.
struct PointRecord {
  std::size_t index = 0;
  std::string hash, label;
  std::map<std::string, std::string> grid;
  bool has_result = false;  // the record had a "result"
  Observables result;
  std::optional<HistView> pdf_r, pdf_v;  // record key "pdf": "r", "v" (map records have none)
  std::optional<SpectrumRecord> spectrum;
  static PointRecord from_json(const nlohmann::json& j);
  nlohmann::json to_json() const;
};
// from_json of each.
std::vector<PointRecord> point_records(const std::vector<nlohmann::json>& records);

// An observable over seeds (figures, map): mean and standard error of the finite values, n of them.
struct SeedStat {
  double mean = NAN, err = NAN;
  int n = 0;
};
// Of a measured observable. With one finite value, err is that run's own batch-means error (of the record
// the value comes from, the last one with a finite value); with none, all NaN.
SeedStat over_seeds(const std::vector<const PointRecord*>& recs, Measured Observables::*m);
// Of a quantity without an error bar of its own: err from the scatter over seeds only (NaN with one value).
SeedStat over_seeds(const std::vector<const PointRecord*>& recs, double Observables::*f);
SeedStat over_values(const std::vector<double>& v);  // the same over plain numbers (NaNs left out)

}  // namespace microbed::study
