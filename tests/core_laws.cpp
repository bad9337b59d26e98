// Restitution laws and the random law's sampler.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core_helpers.hpp"
#include "microbed/run.hpp"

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

namespace {
// docs/PHYSICS.md §2 written out again, in long double through libm's powl: the power term of each law,
// T = (1-ε)(v/v_c)^p below v_c (r = 1 - T) and, for McNamara–Falcon, T = ε (v/v_c)^(-1/4) above (r = T).
struct LawRef {
  long double r, term;
};
LawRef law_reference(Law law, double v, double eps, double vc) {
  const long double x = static_cast<long double>(v) / vc, e = eps;
  switch (law) {
    case Law::Vdrc:
      if (x < 1) return {1 - (1 - e) * powl(x, 0.2L), (1 - e) * powl(x, 0.2L)};
      return {e, 0};
    case Law::Bizon:
      if (x < 1) return {1 - (1 - e) * powl(x, 0.75L), (1 - e) * powl(x, 0.75L)};
      return {e, 0};
    case Law::McNamaraFalcon:
      if (x < 1) return {1 - (1 - e) * powl(x, 0.2L), (1 - e) * powl(x, 0.2L)};
      return {e * powl(x, -0.25L), e * powl(x, -0.25L)};
    default:
      return {e, 0};
  }
}
}  // namespace

TEST_CASE("every law, fast math off and on, against its definition from 1e-7 v_c to 10 v_c") {
  // Log-spaced speeds over 8 decades, below AND above v_c (at g most Bizon and McNamara–Falcon collisions are
  // above v_c), plus v_c itself and its neighbours. The error allowed is |T| times the arithmetic's relative
  // error plus one rounding of r itself (2^-53 of r ≤ 1, counted as 2^-52):
  //   fast math off (libm's pow): v·(1/v_c) 1.5 ulp, pow 1 ulp (its argument's error scaled by p ≤ 1), the
  //   product with (1-ε) 0.5 ulp: < 4 ulp = 4·2^-52 of T;
  //   fast math on: the fifth root is good to 1e-12 relative (fastmath.hpp, "fast fifth root" above), Bizon's
  //   and McNamara–Falcon's sqrt(sqrt()) to a few ulp: 1e-12 of T.
  // The check is on r's deviation from the reference, so a wrong exponent, a wrong branch or a missing branch
  // (Bizon's v ≥ v_c → ε) fails it by far more: at 10 v_c Bizon's formula below v_c would give r = 0.55.
  Rng rng(1);
  for (double eps : {0.92, 0.5}) {
    for (Law law : {Law::Crc, Law::Vdrc, Law::Bizon, Law::McNamaraFalcon}) {
      for (bool fast : {false, true}) {
        Params p;
        p.law = law;
        p.eps = eps;
        p.r_c = eps;
        p.fast_math = fast;
        const double vc = p.vc();
        const RestitutionLaw r(p);
        const long double rel_err = fast ? 1e-12L : 4 * 0x1p-52L;
        double worst = 0;  // in units of the allowed error
        int above = 0, checked = 0;
        auto check = [&](double v) {
          const LawRef ref = law == Law::Crc ? LawRef{eps, 0} : law_reference(law, v, eps, vc);
          const long double allowed = rel_err * fabsl(ref.term) + 0x1p-52L;
          const double got = r(v, rng);
          const double err = static_cast<double>(fabsl(got - ref.r) / allowed);
          worst = std::max(worst, err);
          above += v >= vc;
          ++checked;
          if (err > 1) {
            CAPTURE(v / vc);
            CAPTURE(got);
            CHECK(static_cast<double>(ref.r) == got);
          }
        };
        const int k_max = 4000;
        for (int k = 0; k <= k_max; ++k) check(vc * std::pow(10.0, -7 + 8.0 * k / k_max));  // 1e-7 .. 10 v_c
        for (double v : {vc, std::nextafter(vc, 0.0), std::nextafter(vc, 1.0), 1.0, 3.0}) check(v);
        CAPTURE(law_name(law));
        CAPTURE(fast);
        CAPTURE(eps);
        const std::string what = std::string(law_name(law)) + (fast ? ", fast math on" : ", fast math off");
        MESSAGE(what << ", eps " << eps << ": worst error " << worst << " of the allowed, " << above << " of "
                     << checked << " speeds ≥ v_c");
        CHECK(worst <= 1.0);
        CHECK(above > checked / 10);  // the range above v_c is covered
      }
    }
  }
}

TEST_CASE("fast math off: short runs give the λ of fast math on within the statistical error") {
  // --fast-math off replaces the fast roots and sin/cos by libm: a different round-off, so a different
  // (chaotic) trajectory of the same physics. The two λ are independent estimates of one value: they agree
  // within k_sigma (4 standard errors of the difference), each batch-means error bar widened by the run's own
  // error_correlation_factor (batches of a short run are correlated: docs/MODEL.md, "Statistics").
  // The default run (VDRC, 1e-4 g) and Bizon's law at g, where most collisions are above v_c.
  Params def;
  def.cycles = 300;
  Params biz;
  biz.law = Law::Bizon;
  biz.g_scale = 1;
  biz.cycles = 300;
  for (const Params& base : {def, biz}) {
    Params on = base, off = base;
    off.fast_math = false;
    const RunResult a = run_protocol(on), b = run_protocol(off);
    const double ea = a.lambda_err * a.error_correlation_factor,
                 eb = b.lambda_err * b.error_correlation_factor;
    CAPTURE(law_name(base.law));
    MESSAGE(law_name(base.law) << " at g_scale " << base.g_scale << ": λ fast math on " << a.lambda << " ± "
                               << ea << ", off " << b.lambda << " ± " << eb << " (" << b.collisions
                               << " collisions)");
    CHECK(a.lambda != b.lambda);  // the switch reached the engine: another trajectory
    CHECK(b.collisions > 0);
    CHECK(std::fabs(a.lambda - b.lambda) < testing::k_sigma(ea, eb));
  }
}
