// The growing histogram behind the automatic velocity range: a value outside doubles the range about its
// centre (bins merged in pairs) and nothing is lost; a range the user set stays fixed and counts what falls
// outside; a near-elastic column, whose velocities pass ±10 A0ω, gets a complete PDF. (Putting PDFs whose
// ranges grew differently on one grid: tests/study_sweep.cpp.)
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "microbed/measure.hpp"
#include "microbed/run.hpp"

using namespace microbed;

TEST_CASE("growing histogram: doubling about the centre keeps every count in the right bin") {
  Histogram h(-1.0, 1.0, 8);
  REQUIRE(h.set_growing(true));
  for (double x : {-0.9, -0.3, 0.1, 0.6, 0.99}) h.add(x);
  CHECK(h.growth == 0);
  h.add(1.5);  // outside: one doubling, to [-2, 2] with bins of 0.5
  CHECK(h.growth == 1);
  CHECK(h.lo == -2.0);
  CHECK(h.hi == 2.0);
  CHECK(h.below + h.above == 0);
  CHECK(h.total == 6);
  // Every value is in the bin a fresh [-2, 2] histogram would put it in.
  Histogram ref(-2.0, 2.0, 8);
  for (double x : {-0.9, -0.3, 0.1, 0.6, 0.99, 1.5}) ref.add(x);
  CHECK(h.counts == ref.counts);
  h.add(-7.0);  // two more doublings: [-8, 8]
  CHECK(h.growth == 3);
  CHECK(h.lo == -8.0);
  CHECK(h.counts[0] == 1);  // -7 in the first bin, [-8, -6)
  double sum = 0;
  for (double c : h.counts) sum += c;
  CHECK(sum == 7);
  // Non-finite values and values beyond the growth cap are counted out of range, not looped on.
  h.add(std::numeric_limits<double>::quiet_NaN());
  h.add(std::numeric_limits<double>::infinity());
  CHECK(h.growth <= Histogram::kMaxGrowth);
  CHECK(h.below + h.above == 2);
  // A bin count not divisible by 4 cannot double about its centre: it stays fixed.
  Histogram odd(-1.0, 1.0, 10);
  CHECK_FALSE(odd.set_growing(true));
  odd.add(3.0);
  CHECK(odd.above == 1);
  CHECK(odd.hi == 1.0);
}

TEST_CASE("near-elastic CRC: the automatic velocity range grows past ±10 A0ω, a set range does not") {
  Params p;
  p.law = Law::Crc;
  p.r_c = 0.995;
  p.cycles = 1000;
  const double aw = p.a0_m() * p.omega();
  const RunResult r = run_protocol(p);
  const Measurement& m = *r.measurement;
  MESSAGE("r = 0.995: v in [" << m.v_min / aw << ", " << m.v_max / aw << "] A0w, range ±"
                              << m.v_hist.hi / aw);
  REQUIRE(std::max(-m.v_min, m.v_max) > kVPdfAutoRange * aw);  // the premise: beyond the initial range
  CHECK(m.v_hist.growth >= 1);
  CHECK(m.v_out_of_range_fraction() == 0);
  CHECK(m.v_hist.lo <= m.v_min);
  CHECK(m.v_hist.hi >= m.v_max);
  CHECK(m.v_hist.hi == doctest::Approx(-m.v_hist.lo));
  double area = 0;
  for (int b = 0; b < m.v_hist.bins(); ++b) area += m.v_hist.density(b) * m.v_hist.width();
  CHECK(area == doctest::Approx(1.0));
  const auto j = r.to_json();
  CHECK(j["v_pdf_range_used"].get<double>() == doctest::Approx(m.v_hist.hi));

  p.v_range = kVPdfAutoRange * aw;  // the same range, set by the user: fixed, the tail counted outside
  const RunResult q = run_protocol(p);
  CHECK(q.measurement->v_hist.growth == 0);
  CHECK(q.measurement->v_out_of_range_fraction() > 0);
}
