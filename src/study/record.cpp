// The typed study record and its JSON boundary. See record.hpp.
#include "microbed/record.hpp"

#include <algorithm>

#include "microbed/analysis.hpp"

namespace microbed::study {

using nlohmann::json;

namespace {

// A number of an object: NaN when j is not an object, the key is missing, null or not a number.
double num(const json& j, const char* k) {
  if (!j.is_object()) return NAN;
  const auto it = j.find(k);
  return it != j.end() && it->is_number() ? it->get<double>() : NAN;
}
std::uint64_t count(const json& j, const char* k) {
  if (!j.is_object()) return 0;
  const auto it = j.find(k);
  return it != j.end() && it->is_number() ? it->get<std::uint64_t>() : 0;
}
bool flag(const json& j, const char* k) {
  if (!j.is_object()) return false;
  const auto it = j.find(k);
  return it != j.end() && it->is_boolean() && it->get<bool>();
}
std::string text(const json& j, const char* k) {
  if (!j.is_object()) return {};
  const auto it = j.find(k);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}
// An array of numbers (null and non-numbers: NaN); empty when not an array.
std::vector<double> numbers(const json& j, const char* k) {
  std::vector<double> v;
  if (!j.is_object() || !j.contains(k) || !j[k].is_array()) return v;
  for (const json& x : j[k]) v.push_back(x.is_number() ? x.get<double>() : NAN);
  return v;
}
// NaN and infinities as null, as RunResult::to_json writes them.
json finite(double x) {
  return std::isfinite(x) ? json(x) : json();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
HistView HistView::of(const Histogram& h) {
  HistView v;
  v.lo = h.lo;
  v.hi = h.hi;
  v.bins = h.bins();
  v.total = h.total;
  v.below = h.below;
  v.above = h.above;
  for (int b = 0; b < v.bins; ++b) v.density.push_back(h.density(b));
  return v;
}

HistView HistView::from_json(const json& h) {
  HistView v;
  if (!h.is_object()) return v;
  v.lo = h.value("lo", 0.0);
  v.hi = h.value("hi", 1.0);
  static const json kNone = json::array();
  const json& d = h.contains("density") && h["density"].is_array() ? h["density"] : kNone;
  v.bins = h.value("bins", static_cast<int>(d.size()));
  v.total = h.value("total", std::uint64_t{0});
  v.below = h.value("below", std::uint64_t{0});
  v.above = h.value("above", std::uint64_t{0});
  v.density.assign(static_cast<std::size_t>(std::max(0, v.bins)), 0.0);
  const int first = h.value("first", 0);
  for (std::size_t b = 0; b < d.size(); ++b)
    if (first + static_cast<int>(b) < v.bins)
      v.density[first + b] = d[b].is_number() ? d[b].get<double>() : 0.0;
  return v;
}

json HistView::to_json() const {
  // A bin's density is 0 exactly when its count is (Histogram::density), so trimming zero densities
  // stores the bins from the first to the last non-empty one.
  json j;
  j["lo"] = lo;
  j["hi"] = hi;
  j["bins"] = bins;
  j["total"] = total;
  j["below"] = below;
  j["above"] = above;
  int first = 0, last = static_cast<int>(density.size()) - 1;
  while (first <= last && density[first] == 0) ++first;
  while (last >= first && density[last] == 0) --last;
  if (first > last) first = 0, last = -1;
  j["first"] = first;
  j["density"] = std::vector<double>(density.begin() + first, density.begin() + last + 1);
  return j;
}

// ---------------------------------------------------------------------------------------------
Observables Observables::from_json(const json& r) {
  Observables o;
  o.lambda = {num(r, "lambda"), num(r, "lambda_err")};
  o.zbar = {num(r, "zbar"), num(r, "zbar_err")};
  o.tau_d_f = {num(r, "tau_d_f"), num(r, "tau_d_f_err")};
  o.mean_r = num(r, "mean_r");
  o.tc_elastic_fraction = num(r, "tc_elastic_fraction");
  o.contact_time_fraction = num(r, "contact_time_fraction");
  o.guard_dissipation_fraction = num(r, "guard_dissipation_fraction");
  o.wall_s = num(r, "wall_s");
  o.collisions = count(r, "collisions");
  o.warmup_collisions = count(r, "warmup_collisions");
  if (r.is_object() && r.contains("warnings") && r["warnings"].is_array())
    for (const json& w : r["warnings"]) o.warnings.push_back(w.is_string() ? w.get<std::string>() : w.dump());
  return o;
}

json Observables::to_json() const {
  json j;
  j["lambda"] = finite(lambda.value);
  j["lambda_err"] = finite(lambda.err);
  j["zbar"] = finite(zbar.value);
  j["zbar_err"] = finite(zbar.err);
  j["tau_d_f"] = finite(tau_d_f.value);
  j["tau_d_f_err"] = finite(tau_d_f.err);
  j["mean_r"] = finite(mean_r);
  j["tc_elastic_fraction"] = finite(tc_elastic_fraction);
  j["contact_time_fraction"] = finite(contact_time_fraction);
  j["guard_dissipation_fraction"] = finite(guard_dissipation_fraction);
  j["wall_s"] = finite(wall_s);
  j["collisions"] = collisions;
  j["warmup_collisions"] = warmup_collisions;
  j["warnings"] = warnings;
  return j;
}

// ---------------------------------------------------------------------------------------------
SpectrumPeak SpectrumPeak::from_json(const json& j) {
  return {num(j, "freq"), num(j, "period_collisions"), num(j, "period_cycles"), num(j, "power"),
          num(j, "prominence")};
}

json SpectrumPeak::to_json() const {
  return {{"freq", freq},
          {"period_collisions", period_collisions},
          {"period_cycles", period_cycles},
          {"power", power},
          {"prominence", prominence}};
}

SpectrumRecord SpectrumRecord::from_json(const json& j) {
  SpectrumRecord s;
  s.n = count(j, "n");
  s.truncated = flag(j, "truncated");
  s.segment = count(j, "segment");
  s.segments = count(j, "segments");
  s.mean = num(j, "mean");
  s.variance = num(j, "variance");
  s.constant = flag(j, "constant");
  s.collisions_per_cycle = num(j, "collisions_per_cycle");
  s.peak_to_median = num(j, "peak_to_median");
  s.low_freq_exponent = num(j, "low_freq_exponent");
  s.low_freq_exponent_err = num(j, "low_freq_exponent_err");
  s.integrated_correlation_collisions = num(j, "integrated_correlation_collisions");
  s.freq = numbers(j, "freq");
  s.power = numbers(j, "power");
  s.acf = numbers(j, "acf");
  if (j.is_object() && j.contains("peaks") && j["peaks"].is_array())
    for (const json& p : j["peaks"]) s.peaks.push_back(SpectrumPeak::from_json(p));
  return s;
}

json SpectrumRecord::to_json() const {
  // The keys and value types of the spectrum runner's record (figures.cpp) since "spectrum-v2".
  json sp;
  sp["n"] = n;
  sp["truncated"] = truncated;
  sp["segment"] = segment;
  sp["segments"] = segments;
  sp["mean"] = mean;
  sp["variance"] = variance;
  sp["constant"] = constant;
  sp["collisions_per_cycle"] = collisions_per_cycle;
  sp["peak_to_median"] = peak_to_median;
  sp["low_freq_exponent"] = low_freq_exponent;
  sp["low_freq_exponent_err"] = low_freq_exponent_err;
  sp["freq"] = freq;
  sp["power"] = power;
  sp["acf"] = acf;
  sp["integrated_correlation_collisions"] = integrated_correlation_collisions;
  sp["peaks"] = json::array();
  for (const auto& p : peaks) sp["peaks"].push_back(p.to_json());
  return sp;
}

// ---------------------------------------------------------------------------------------------
PointRecord PointRecord::from_json(const json& j) {
  PointRecord r;
  if (!j.is_object()) return r;
  r.index = static_cast<std::size_t>(count(j, "index"));
  r.hash = text(j, "hash");
  r.label = text(j, "label");
  if (j.contains("grid") && j["grid"].is_object())
    for (auto it = j["grid"].begin(); it != j["grid"].end(); ++it)
      r.grid[it.key()] = it->is_string() ? it->get<std::string>() : it->dump();
  r.has_result = j.contains("result");
  if (r.has_result) r.result = Observables::from_json(j["result"]);
  if (j.contains("pdf") && j["pdf"].is_object()) {
    const json& p = j["pdf"];
    if (p.contains("r")) r.pdf_r = HistView::from_json(p["r"]);
    if (p.contains("v")) r.pdf_v = HistView::from_json(p["v"]);
  }
  if (j.contains("spectrum") && j["spectrum"].is_object())
    r.spectrum = SpectrumRecord::from_json(j["spectrum"]);
  return r;
}

json PointRecord::to_json() const {
  json j;
  j["index"] = index;
  j["hash"] = hash;
  j["label"] = label;
  j["grid"] = grid;
  if (has_result) j["result"] = result.to_json();
  if (pdf_r || pdf_v) {
    j["pdf"] = json::object();
    if (pdf_r) j["pdf"]["r"] = pdf_r->to_json();
    if (pdf_v) j["pdf"]["v"] = pdf_v->to_json();
  }
  if (spectrum) j["spectrum"] = spectrum->to_json();
  return j;
}

std::vector<PointRecord> point_records(const std::vector<json>& records) {
  std::vector<PointRecord> v;
  v.reserve(records.size());
  for (const json& j : records) v.push_back(PointRecord::from_json(j));
  return v;
}

// ---------------------------------------------------------------------------------------------
SeedStat over_values(const std::vector<double>& v) {
  std::vector<double> f;
  for (double x : v)
    if (std::isfinite(x)) f.push_back(x);
  SeedStat s;
  if (f.empty()) return s;
  const analysis::MeanErr me = analysis::mean_err(f);
  s.mean = me.mean;
  s.err = me.n >= 2 ? me.err : NAN;
  s.n = me.n;
  return s;
}
SeedStat over_seeds(const std::vector<const PointRecord*>& recs, Measured Observables::*m) {
  std::vector<double> v;
  double single_err = NAN;
  for (const PointRecord* r : recs) {
    const Measured& x = r->result.*m;
    if (std::isfinite(x.value)) {
      v.push_back(x.value);
      single_err = x.err;
    }
  }
  SeedStat s = over_values(v);
  if (s.n == 1) s.err = single_err;
  return s;
}
SeedStat over_seeds(const std::vector<const PointRecord*>& recs, double Observables::*f) {
  std::vector<double> v;
  for (const PointRecord* r : recs) v.push_back(r->result.*f);
  return over_values(v);
}

}  // namespace microbed::study
