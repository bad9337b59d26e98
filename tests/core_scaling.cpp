// Statistical physics checks: CRC is invariant under g at fixed Γ; fluidised VDRC results do not depend
// on t_c. Short runs; tolerances from the runs' own batch-means error bars.
#include <doctest/doctest.h>

#include <cmath>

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
  CHECK(a.time_cycles() == doctest::Approx(b.time_cycles()).epsilon(1e-9));
  for (size_t i = 0; i < za.size(); ++i) {
    CHECK(za[i] == doctest::Approx(zb[i]).epsilon(1e-8));
    CHECK(va[i] * vs == doctest::Approx(vb[i]).epsilon(1e-6));
  }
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

TEST_CASE("fluidised VDRC (Gamma = 10, 1e-4 g): no dependence on t_c over two decades") {
  Params p;  // paper default, shorter
  p.warmup = 2000;
  p.cycles = 800;
  RunResult ref;
  bool first = true;
  for (double tc : {1e-6, 1e-5, 1e-4}) {
    p.set_tc(tc);
    const RunResult r = run_protocol(p);
    CAPTURE(tc);
    if (first) {
      ref = r;
      first = false;
      continue;
    }
    CHECK(std::fabs(r.lambda - ref.lambda) < k_sigma(r.lambda_err, ref.lambda_err));
    CHECK(std::fabs(r.tau_d_f - ref.tau_d_f) < k_sigma(r.tau_d_f_err, ref.tau_d_f_err));
    CHECK(r.tc_elastic_fraction < 0.01);
  }
}

TEST_CASE("fluidised VDRC at g (Gamma = 10): no dependence on t_c over two decades either") {
  Params p;
  p.g_scale = 1;
  p.warmup = 2000;
  p.cycles = 800;
  RunResult ref;
  bool first = true;
  for (double tc : {1e-8, 1e-7, 1e-6}) {  // the default at g is 1e-7 s
    p.set_tc(tc);
    const RunResult r = run_protocol(p);
    CAPTURE(tc);
    if (first) {
      ref = r;
      first = false;
      continue;
    }
    CHECK(std::fabs(r.lambda - ref.lambda) < k_sigma(r.lambda_err, ref.lambda_err));
    CHECK(std::fabs(r.zbar - ref.zbar) < k_sigma(r.zbar_err, ref.zbar_err));
    CHECK(std::fabs(r.tau_d_f - ref.tau_d_f) < k_sigma(r.tau_d_f_err, ref.tau_d_f_err));
    CHECK(r.tc_elastic_fraction < 0.01);
  }
}

TEST_CASE("steady state: P_in equals P_diss within the drift of <E>") {
  Params p;
  p.warmup = 2000;
  p.cycles = 800;
  const RunResult r = run_protocol(p);
  const double t = p.cycles * p.period();
  // |P_in - P_diss| T is the change of E over the window: bounded by a few times the spread of E.
  CHECK(std::fabs(r.power_in - r.power_diss) * t < 20 * r.mean_energy);
  CHECK(r.power_diss > 0);
}
