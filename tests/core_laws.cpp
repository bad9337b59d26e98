// Restitution laws and the random law's sampler.
#include <doctest/doctest.h>

#include <cmath>

#include "core_helpers.hpp"

using namespace microbed;

TEST_CASE("restitution laws match their definitions") {
  Params p;
  const double vc = p.vc();
  Rng rng(1);
  CHECK(vc == doctest::Approx(std::sqrt(9.8 * 0.01)));
  p.law = Law::Crc;
  CHECK(RestitutionLaw(p)(0.1, rng) == 0.92);
  p.law = Law::Vdrc;
  RestitutionLaw vd(p);
  CHECK(vd(0.0, rng) == 1.0);
  CHECK(vd(0.5 * vc, rng) == doctest::Approx(1 - 0.08 * std::pow(0.5, 0.2)).epsilon(1e-15));
  CHECK(vd(2 * vc, rng) == 0.92);
  p.law = Law::Bizon;
  CHECK(RestitutionLaw(p)(0.5 * vc, rng) == doctest::Approx(1 - 0.08 * std::pow(0.5, 0.75)).epsilon(1e-15));
  p.law = Law::McNamaraFalcon;
  RestitutionLaw mf(p);
  CHECK(mf(0.5 * vc, rng) == doctest::Approx(vd(0.5 * vc, rng)).epsilon(1e-15));
  CHECK(mf(4 * vc, rng) == doctest::Approx(0.92 * std::pow(4.0, -0.25)).epsilon(1e-15));
  CHECK(mf(vc * (1 + 1e-12), rng) == doctest::Approx(0.92).epsilon(1e-9));  // continuous at v_c
}

TEST_CASE("VDRC law matches 1 - (1-eps)(v/vc)^(1/5) with std::pow to 1e-12 over the speeds that occur") {
  // The law folds (1-ε) vc^(-1/5) into its fifth root's exponent table; compared with the definition
  // evaluated by libm, log-uniform over 1e-12 vc .. vc and at every exponent's edges, for several ε.
  Rng rng(11);
  for (double eps : {0.5, 0.92, 0.999}) {
    Params p;
    p.law = Law::Vdrc;
    p.eps = eps;
    const double vc = p.vc();
    RestitutionLaw law(p);
    double worst = 0;
    auto check = [&](double v) {
      const double ref = 1 - (1 - eps) * std::pow(v / vc, 0.2);
      worst = std::max(worst, std::fabs(law(v, rng) - ref) / ref);
    };
    for (int k = 0; k < 200'000; ++k) check(vc * std::pow(10.0, -12 * rng.uniform()));
    for (int e = -40; std::ldexp(1.0, e) < vc; ++e) {  // the binary exponent's edges of v itself
      check(std::ldexp(1.0, e));
      check(std::nextafter(std::ldexp(1.0, e), 0.0));
    }
    CAPTURE(eps);
    MESSAGE("worst relative error of the VDRC law, eps = " << eps << ": " << worst);
    CHECK(worst < 1e-12);
    CHECK(law(std::nextafter(vc, 0.0), rng) == doctest::Approx(eps).epsilon(1e-12));  // continuous at v_c
    CHECK(law(1e-310, rng) == doctest::Approx(1.0).epsilon(1e-12));                   // subnormal speeds
  }
}

TEST_CASE("law random reproduces the PDF it draws from") {
  Params p;
  p.law = Law::Random;
  p.r_pdf_edges = {0.5, 0.7, 0.9, 1.0};
  p.r_pdf_density = {1.0, 0.0, 6.0};  // masses 0.2, 0, 0.6 -> normalised 0.25, 0, 0.75
  RestitutionLaw law(p);
  Rng rng(99);
  const int n = 200000;
  int in0 = 0, in1 = 0, in2 = 0;
  double sum = 0;
  for (int k = 0; k < n; ++k) {
    const double r = law(0.1, rng);
    REQUIRE(r >= 0.5);
    REQUIRE(r <= 1.0);
    sum += r;
    (r < 0.7 ? in0 : r < 0.9 ? in1 : in2)++;
  }
  const double sd = std::sqrt(0.25 * 0.75 / n);  // binomial error of a fraction
  CHECK(std::fabs(in0 / double(n) - 0.25) < 4 * sd);
  CHECK(in1 == 0);
  CHECK(std::fabs(in2 / double(n) - 0.75) < 4 * sd);
  CHECK(sum / n == doctest::Approx(law.pdf().mean()).epsilon(1e-3));
}

TEST_CASE("fast fifth root matches std::pow to 1e-12 relative") {
  Rng rng(5);
  double worst = 0;
  for (int k = 0; k < 2'000'000; ++k) {
    // Log-uniform over 1e-30 .. 1e3, plus exact powers of two and edges of the table cells.
    const double x = std::pow(10.0, -30 + 33 * rng.uniform());
    const double ref = std::pow(x, 0.2);
    worst = std::max(worst, std::fabs(fastmath::root5(x) - ref) / ref);
  }
  for (int e = -60; e <= 60; ++e)
    for (int k = 0; k <= 256; ++k) {
      const double x = std::ldexp(1.0 + k / 256.0, e);
      const double ref = std::pow(x, 0.2);
      worst = std::max(worst, std::fabs(fastmath::root5(x) - ref) / ref);
      const double xm = std::nextafter(x, 0.0);
      worst = std::max(worst, std::fabs(fastmath::root5(xm) - std::pow(xm, 0.2)) / std::pow(xm, 0.2));
    }
  MESSAGE("worst relative error of root5: " << worst);
  CHECK(worst < 1e-12);
  CHECK(fastmath::root5(0.0) == 0.0);
  CHECK(fastmath::root5(1.0) == 1.0);
}

TEST_CASE("fast sincos matches std::sin and std::cos to 2 ulp over the plate's phase range") {
  // The engine evaluates the plate at phases ωt below ~2π·200 (the epoch moves by whole cycles every 64);
  // the fast path covers |x| <= 2^19 π/2, beyond which libm is used.
  Rng rng(11);
  auto ulps = [](double a, double ref) {
    // Error in units of the last place of the reference; near a zero of sin or cos, in units of the last
    // place of 2^-10 (absolute 2e-19: the Cody-Waite tail of π/2 is good to 7e-27 per multiple, so the
    // absolute error there is k·7e-27 < 4e-21, far below anything the plate position can resolve).
    const double scale = std::max(std::fabs(ref), 0x1p-10);
    return std::fabs(a - ref) / (std::nextafter(scale, 2 * scale) - scale);
  };
  double worst_s = 0, worst_c = 0;
  auto check = [&](double x) {
    const auto sc = fastmath::sincos(x);
    worst_s = std::max(worst_s, ulps(sc.s, std::sin(x)));
    worst_c = std::max(worst_c, ulps(sc.c, std::cos(x)));
  };
  for (int k = 0; k < 2'000'000; ++k) check(-2000 + 4000 * rng.uniform());
  for (int k = 0; k < 200'000; ++k) check(-823549.0 + 2 * 823549.0 * rng.uniform());
  for (int k = -5000; k <= 5000; ++k) {  // near the multiples of π/4, where the quadrant changes
    const double x = k * (kPi / 4);
    for (double y : {x, std::nextafter(x, -1e9), std::nextafter(x, 1e9)}) check(y);
  }
  MESSAGE("worst error of fast sincos: sin " << worst_s << " ulp, cos " << worst_c << " ulp");
  CHECK(worst_s <= 2.0);
  CHECK(worst_c <= 2.0);
  // Exact values and the libm fallback.
  CHECK(fastmath::sincos(0.0).s == 0.0);
  CHECK(fastmath::sincos(0.0).c == 1.0);
  CHECK(fastmath::sincos(1e7).s == std::sin(1e7));
  CHECK(std::isnan(fastmath::sincos(std::nan("")).s));
}
