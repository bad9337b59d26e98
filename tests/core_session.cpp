// Session: the one implementation of the protocol and of the observables that every front end drives.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "microbed/run.hpp"
#include "microbed/session.hpp"

using namespace microbed;

namespace {
Params short_run() {
  Params p;  // the paper's default column, short
  p.cycles = 40;
  p.warmup = 200;
  p.seed = 7;
  return p;
}
}  // namespace

TEST_CASE("Session: one advance_to over the whole measurement gives run_protocol's result bit for bit") {
  // run_protocol advances sample by sample; a single advance_to(t0 + cycles) samples on the same grid
  // inside. Both must call the engine with the same targets (a target on the grid is not advanced to a
  // second time), so every observable is equal to the last bit.
  const Params p = short_run();
  const RunResult a = run_protocol(p);
  SessionOptions so;
  so.sample_limit = static_cast<std::uint64_t>(std::llround(p.cycles * p.samples_per_cycle));
  Session s(p, so);
  // The warm-up in uneven chunks: collisions are counted exactly, so chunking does not matter either.
  for (std::uint64_t chunk = 1; !s.warm_up(chunk); chunk = chunk * 3 + 1) {
  }
  CHECK(s.warmup_collisions() == s.warmup_target());
  s.begin_measurement();
  CHECK(s.measure_start() == std::ceil(s.measure_start()));
  s.advance_to(s.measure_start() + p.cycles);
  const RunResult b = s.result(1.0);
  CHECK(b.samples == a.samples);
  CHECK(b.samples == so.sample_limit);
  CHECK(b.collisions == a.collisions);
  CHECK(b.warmup_collisions == a.warmup_collisions);
  CHECK(b.lambda == a.lambda);
  CHECK(b.lambda_err == a.lambda_err);
  CHECK(b.zbar == a.zbar);
  CHECK(b.tau_d_f == a.tau_d_f);
  CHECK(b.tau_d_f_err == a.tau_d_f_err);
  CHECK(b.power_in == a.power_in);
  CHECK(b.sim_time_s == a.sim_time_s);
  CHECK(b.measurement->r_all.counts == a.measurement->r_all.counts);
}

TEST_CASE("Session: the result's observables are observables() over the protocol's duration") {
  const Params p = short_run();
  SessionOptions so;
  so.sample_limit = static_cast<std::uint64_t>(std::llround(p.cycles * p.samples_per_cycle));
  Session s(p, so);
  while (!s.warm_up(1000)) {
  }
  s.begin_measurement();
  s.advance_to(s.measure_start() + p.cycles);
  const RunResult r = s.result(1.0);
  const Observables o = s.observables(p.cycles * p.period());
  CHECK(r.lambda == o.lambda);
  CHECK(r.tau_d_f == o.tau_d_f);
  CHECK(r.tc_elastic_fraction == o.tc_elastic_fraction);
  CHECK(r.guard_dissipation_fraction == o.guard_dissipation_fraction);
  // Live (duration since the statistics began): the engine stopped at t0 + cycles, so the same duration
  // up to the rounding of the clock.
  const Observables live = s.observables();
  CHECK(live.duration_s == doctest::Approx(p.cycles * p.period()).epsilon(1e-9));
  CHECK(std::isfinite(r.tau_d_f));
  CHECK(r.tau_d_f > 0);
  CHECK(r.tau_d_f_err > 0);
}

TEST_CASE("Session: a live column samples on its grid, restarts its statistics and refuses bad parameters") {
  Params p = short_run();
  SessionOptions so;
  so.warm_up = false;
  Session s(p, so);
  int hooked = 0;
  s.on_sample = [&](const Session&) { ++hooked; };
  s.begin_measurement();
  CHECK(s.measure_start() == 0.0);
  // Uneven chunks, off the grid: every grid time up to t is sampled once.
  double t = 0;
  for (int k = 0; k < 500; ++k) {
    t += 0.0137 * (1 + k % 5);
    s.advance_to(t);
  }
  const auto spc = static_cast<std::uint64_t>(p.samples_per_cycle);
  const auto expect =
      static_cast<std::uint64_t>(std::floor(t * static_cast<double>(spc))) + 1;  // t = 0 included
  CHECK(s.measurement().samples() == expect);
  CHECK(hooked == static_cast<int>(expect));
  CHECK(s.engine().time_cycles() == doctest::Approx(t).epsilon(1e-12));
  const Snapshot snap = s.snapshot();
  CHECK(std::isfinite(snap.lambda));
  CHECK(std::isfinite(snap.tau_d_f));
  CHECK(snap.samples == expect);
  CHECK(snap.collisions == s.engine().counters().collisions);

  const std::uint64_t before = s.total_collisions();
  s.reset_statistics();
  CHECK(s.measurement().samples() == 0);
  CHECK(s.total_collisions() == before);
  CHECK(s.stats_since_s() == s.engine().time_s());
  CHECK(std::isnan(s.snapshot().tau_d_f));
  CHECK(s.next_sample_time() >= s.engine().time_cycles() - 1e-9);
  CHECK(s.next_sample_time() < s.engine().time_cycles() + 1.0 / static_cast<double>(spc) + 1e-9);

  // A bad change leaves everything as it was.
  Params bad = s.params();
  bad.gamma = -1;
  const double t_before = s.engine().time_cycles();
  CHECK_THROWS_AS(s.reconfigure(bad, false), std::invalid_argument);
  CHECK(s.params().gamma == p.gamma);
  CHECK(s.engine().time_cycles() == t_before);

  // A good one restarts the statistics; a fresh column goes back to t = 0 and its grid with it.
  Params g2 = s.params();
  g2.gamma = 3;
  s.reconfigure(g2, true);
  CHECK(s.params().gamma == 3);
  CHECK(s.engine().time_cycles() == 0.0);
  CHECK(s.measure_start() == 0.0);
  CHECK(s.next_sample_time() == 0.0);
  CHECK(s.measurement().samples() == 0);
  s.advance_to(2.0);
  CHECK(s.measurement().samples() == 2 * spc + 1);
}

TEST_CASE("Session: the sample limit stops sampling, not the clock") {
  Params p = short_run();
  SessionOptions so;
  so.warm_up = false;
  so.sample_limit = 10;
  Session s(p, so);
  s.begin_measurement();
  s.advance_to(5.0);
  CHECK(s.measurement().samples() == 10);
  CHECK(s.engine().time_cycles() == doctest::Approx(5.0));
}
