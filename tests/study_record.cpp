// The typed study record (record.hpp): PointRecord through to_json/from_json (and through text, as in a
// cache file), and reading a record as run_sweep writes it.
#include <doctest/doctest.h>

#include <cmath>

#include "microbed/record.hpp"
#include "microbed/sweep.hpp"

using namespace microbed;
using namespace microbed::study;
using nlohmann::json;

namespace {

PointRecord sample_record() {
  PointRecord r;
  r.index = 42;
  r.hash = "0123456789abcdef";
  r.label = "law=vdrc g-scale=1e-4 gamma=10";
  r.grid = {{"law", "vdrc"}, {"g-scale", "1e-4"}, {"gamma", "10"}};
  r.has_result = true;
  r.result.lambda = {0.1 + 0.2, 1.0 / 3};  // not short decimals: the text must keep every bit
  r.result.zbar = {2.5, NAN};              // a missing error bar
  r.result.tau_d_f = {12.75, 0.125};
  r.result.mean_r = 0.9312345678901234;
  r.result.tc_elastic_fraction = 0;
  r.result.contact_time_fraction = 1e-300;
  r.result.wall_s = 3.25;
  r.result.collisions = 18446744073709551615ULL;  // the largest count
  r.result.warmup_collisions = 30000;
  r.result.warnings = {"the guard dominates", "τ_D f ≈ run length"};
  HistView h;
  h.lo = 0.25, h.hi = 1.25, h.bins = 8, h.total = 7, h.below = 1, h.above = 2;
  h.density = {0, 0, 0.4, 0, 1.6 / 3, 0.8, 0, 0};  // empty bins at both ends and inside
  r.pdf_r = h;
  SpectrumRecord s;
  s.n = 5000, s.segment = 256, s.segments = 38, s.truncated = true, s.constant = false;
  s.mean = 0.93, s.variance = 1e-4, s.collisions_per_cycle = 7.5, s.peak_to_median = 12;
  s.low_freq_exponent = -0.5, s.low_freq_exponent_err = NAN, s.integrated_correlation_collisions = 3.5;
  s.freq = {0.001, 0.01, 0.5};
  s.power = {1e-3, 2e-4, 3e-5};
  s.acf = {1, 0.5, -0.25};
  s.peaks = {{0.125, 8, 8 / 7.5, 3e-3, 40}};
  r.spectrum = s;
  return r;
}

bool same(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

void check_same(const PointRecord& a, const PointRecord& b) {
  CHECK(a.index == b.index);
  CHECK(a.hash == b.hash);
  CHECK(a.label == b.label);
  CHECK(a.grid == b.grid);
  CHECK(a.has_result == b.has_result);
  const Observables &x = a.result, &y = b.result;
  CHECK(x.lambda.value == y.lambda.value);
  CHECK(x.lambda.err == y.lambda.err);
  CHECK(x.zbar.value == y.zbar.value);
  CHECK(std::isnan(y.zbar.err));
  CHECK(x.tau_d_f.err == y.tau_d_f.err);
  CHECK(x.mean_r == y.mean_r);
  CHECK(x.contact_time_fraction == y.contact_time_fraction);
  CHECK(same(x.guard_dissipation_fraction, y.guard_dissipation_fraction));
  CHECK(x.collisions == y.collisions);
  CHECK(x.warmup_collisions == y.warmup_collisions);
  CHECK(x.warnings == y.warnings);
  REQUIRE(b.pdf_r.has_value());
  CHECK(*a.pdf_r == *b.pdf_r);
  CHECK(!b.pdf_v.has_value());
  REQUIRE(b.spectrum.has_value());
  const SpectrumRecord &s = *a.spectrum, &t = *b.spectrum;
  CHECK(s.n == t.n);
  CHECK(s.segments == t.segments);
  CHECK(t.truncated);
  CHECK(s.collisions_per_cycle == t.collisions_per_cycle);
  CHECK(std::isnan(t.low_freq_exponent_err));
  CHECK(s.acf == t.acf);
  CHECK(s.power == t.power);
  REQUIRE(t.peaks.size() == 1);
  CHECK(s.peaks[0].period_cycles == t.peaks[0].period_cycles);
}

}  // namespace

TEST_CASE("PointRecord round-trips through to_json/from_json and through JSON text") {
  const PointRecord r = sample_record();
  check_same(r, PointRecord::from_json(r.to_json()));
  check_same(r, PointRecord::from_json(json::parse(r.to_json().dump())));
  // The PDF is stored in its trimmed form: from the first to the last non-empty bin.
  const json pj = r.to_json()["pdf"]["r"];
  CHECK(pj["first"] == 2);
  CHECK(pj["density"].size() == 4);
}

TEST_CASE("PointRecord reads a record as run_sweep writes it, what is missing is NaN or absent") {
  Histogram h(0.0, 1.0, 10);
  for (double x : {0.31, 0.35, 0.52, 0.52, 0.99}) h.add(x);
  h.add(1.5);  // above the range
  json rec;
  rec["index"] = 3;
  rec["hash"] = "feedfacefeedface";
  rec["grid"] = {{"law", "crc"}, {"n", "10"}};
  rec["result"] = {{"lambda", 1.5}, {"lambda_err", nullptr}, {"collisions", 12}, {"warnings", json::array()}};
  rec["pdf"] = {{"r", HistView::of(h).to_json()}};
  const PointRecord p = PointRecord::from_json(rec);
  CHECK(p.index == 3);
  CHECK(p.grid.at("n") == "10");
  CHECK(p.result.lambda.value == 1.5);
  CHECK(std::isnan(p.result.lambda.err));  // null
  CHECK(std::isnan(p.result.zbar.value));  // missing
  CHECK(p.result.collisions == 12);
  REQUIRE(p.pdf_r.has_value());
  CHECK(*p.pdf_r == HistView::of(h));
  CHECK(p.pdf_r->above == 1);
  CHECK(p.pdf_r->density[5] == doctest::Approx(2 / (6 * 0.1)));
  CHECK(!p.pdf_v.has_value());
  CHECK(!p.spectrum.has_value());
  CHECK(!PointRecord::from_json(json::object()).has_result);
}

TEST_CASE("over_seeds: NaN values left out, and one finite value keeps its own run's error bar") {
  std::vector<PointRecord> recs(3);
  recs[0].result.lambda = {0.5, 0.01};
  recs[1].result.lambda = {0.7, 0.02};
  recs[2].result.lambda = {NAN, 0.2};  // a failed run last: neither its value nor its error counts
  recs[0].result.mean_r = 0.9;
  recs[1].result.mean_r = NAN;
  recs[2].result.mean_r = 0.8;
  const std::vector<const PointRecord*> one{&recs[0], &recs[2]}, two{&recs[0], &recs[1], &recs[2]};
  const SeedStat s1 = over_seeds(one, &Observables::lambda);
  CHECK(s1.n == 1);
  CHECK(s1.mean == 0.5);
  CHECK(s1.err == 0.01);
  // Two finite values: the standard error over seeds, |0.7 - 0.5| / 2 (sd 0.1414 / sqrt 2), to round-off.
  const SeedStat s2 = over_seeds(two, &Observables::lambda);
  CHECK(s2.n == 2);
  CHECK(s2.mean == doctest::Approx(0.6).epsilon(1e-15));
  CHECK(s2.err == doctest::Approx(0.1).epsilon(1e-14));
  // A quantity without an error bar: with one finite value there is no error from the seeds.
  const SeedStat m = over_seeds(two, &Observables::mean_r);
  CHECK(m.n == 2);
  CHECK(m.mean == doctest::Approx(0.85).epsilon(1e-15));
  const SeedStat m1 = over_seeds(std::vector<const PointRecord*>{&recs[1]}, &Observables::mean_r);
  CHECK(m1.n == 0);
  CHECK(std::isnan(m1.mean));
  CHECK(std::isnan(m1.err));
  CHECK(std::isnan(over_seeds(std::vector<const PointRecord*>{&recs[0]}, &Observables::mean_r).err));
  CHECK(csv_number(NAN).empty());
  CHECK(csv_number(0.25) == "0.25");
}
