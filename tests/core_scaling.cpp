// Statistical physics checks: CRC is invariant under g at fixed Γ; fluidised VDRC results do not depend
// on t_c. Short runs; tolerances from the runs' own batch-means error bars.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "core_helpers.hpp"
#include "microbed/run.hpp"

using namespace microbed;
using microbed::testing::k_sigma;

namespace {
Params base_crc(double gs) {
  Params p;
  p.law = Law::Crc;
  p.gamma = 10;
  p.g_scale = gs;
  p.warmup = 2000;
  p.cycles = 600;
  // t_c: the default rule, scaled like the time unit sqrt(d/g)
  return p;
}
}  // namespace

TEST_CASE("CRC at fixed Gamma: the same trajectory in scaled units for g and 1e-4 g") {
  Engine a(base_crc(1.0)), b(base_crc(1e-4));
  // Short: the dynamics is chaotic, so round-off (which differs between the two scales) grows.
  a.advance_collisions(30);
  b.advance_collisions(30);
  std::vector<double> za, va, zb, vb;
  a.state(za, va);
  b.state(zb, vb);
  const double vs = std::sqrt(1e-4);  // velocities scale like sqrt(g)
  // Relative to the scales of the problem (doctest's Approx would compare these small numbers absolutely):
  // positions to the column's extent N d, velocities to the 1e-4 g column's A0ω. After 30 collisions the
  // two differ by round-off grown through the chaos: 1e-16 (z) and 7e-16 (v) of the scale measured here;
  // 1e-12 leaves a factor 1000 for another trajectory's growth, and a wrong scaling is off by O(1).
  const double z_scale = za.size() * kD, v_scale = base_crc(1e-4).a0_m() * base_crc(1e-4).omega();
  CHECK(std::fabs(a.time_cycles() - b.time_cycles()) < 1e-12 * a.time_cycles());
  double dz = 0, dv = 0;
  for (size_t i = 0; i < za.size(); ++i) {
    CAPTURE(i);
    CHECK(std::fabs(za[i] - zb[i]) < 1e-12 * z_scale);
    CHECK(std::fabs(va[i] * vs - vb[i]) < 1e-12 * v_scale);
    dz = std::max(dz, std::fabs(za[i] - zb[i]) / z_scale);
    dv = std::max(dv, std::fabs(va[i] * vs - vb[i]) / v_scale);
  }
  MESSAGE("largest deviation: z " << dz << " of N d, v " << dv << " of A0w");
}

TEST_CASE("CRC at fixed Gamma: lambda, Zbar, tau_D f equal for g and 1e-4 g within error") {
  const RunResult a = run_protocol(base_crc(1.0));
  const RunResult b = run_protocol(base_crc(1e-4));
  CHECK(std::fabs(a.lambda - b.lambda) < k_sigma(a.lambda_err, b.lambda_err));
  CHECK(std::fabs(a.zbar - b.zbar) < k_sigma(a.zbar_err, b.zbar_err));
  CHECK(std::fabs(a.tau_d_f - b.tau_d_f) < k_sigma(a.tau_d_f_err, b.tau_d_f_err));
  CHECK(a.lambda_err > 0);
  CHECK(a.lambda_err < 0.1 * a.lambda);  // the test has resolving power
}

namespace {
// λ, Z̄ and τ_D f of the fluidised paper-default column (shorter) at the given g do not change over the three
// t_c (a decade either side of the middle one), within the runs' combined errors; the guard flags < 1 %.
void check_tc_independent(double g_scale, std::initializer_list<double> tcs) {
  Params p;
  p.g_scale = g_scale;
  p.warmup = 2000;
  p.cycles = 800;
  RunResult ref;
  bool first = true;
  for (double tc : tcs) {
    p.set_tc(tc);
    const RunResult r = run_protocol(p);
    CAPTURE(tc);
    CHECK(r.tc_elastic_fraction < 0.01);
    if (first) {
      ref = r;
      first = false;
      continue;
    }
    CHECK(std::fabs(r.lambda - ref.lambda) < k_sigma(r.lambda_err, ref.lambda_err));
    CHECK(std::fabs(r.zbar - ref.zbar) < k_sigma(r.zbar_err, ref.zbar_err));
    CHECK(std::fabs(r.tau_d_f - ref.tau_d_f) < k_sigma(r.tau_d_f_err, ref.tau_d_f_err));
  }
}
}  // namespace

TEST_CASE("fluidised VDRC (Gamma = 10, 1e-4 g): no dependence on t_c over two decades") {
  check_tc_independent(1e-4, {1e-6, 1e-5, 1e-4});
}

TEST_CASE("fluidised VDRC at g (Gamma = 10): no dependence on t_c over two decades either") {
  check_tc_independent(1.0, {1e-8, 1e-7, 1e-6});  // the default at g is 1e-7 s
}

TEST_CASE("steady state: P_in equals P_diss within the change of E over the window") {
  Params p;
  p.warmup = 2000;
  p.cycles = 800;
  RunOptions o;
  o.keep_series = true;
  const RunResult r = run_protocol(p, o);
  const double t = p.cycles * p.period();
  // (P_in - P_diss) T = E(end) - E(start) exactly (the ledger). The window (800 cycles) is ~70 τ_D long,
  // so E(end) and E(start) are two independent draws of the stationary E, sd σ_E each: ΔE has sd √2 σ_E,
  // and 4 of those bound it. σ_E from the sampled E.
  const auto& s = r.measurement->series;
  REQUIRE(s.size() > 100);
  double m1 = 0, m2 = 0;
  for (const auto& row : s) m1 += row.energy / s.size(), m2 += row.energy * row.energy / s.size();
  const double sd_e = std::sqrt(m2 - m1 * m1);
  MESSAGE("(P_in - P_diss) T = " << (r.power_in - r.power_diss) * t << " J/kg, sd of E " << sd_e << ", <E> "
                                 << r.mean_energy);
  CHECK(sd_e > 0);
  CHECK(std::fabs(r.power_in - r.power_diss) * t < 4 * std::sqrt(2.0) * sd_e);
  CHECK(r.power_diss > 0);
}
