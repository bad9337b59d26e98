// A standalone event-loop benchmark for callgrind: a fixed number of collisions, so instruction counts are
// repeatable on a noisy machine:
//   valgrind --tool=callgrind build/release/tests/bench/microbed_bench_engine [COLLISIONS [N [GAMMA [LAW]]]]
// Defaults: 1e6 collisions of the paper's default case (N = 10, VDRC, Γ = 10, 1e-4 g), after a warm-up of
// 2000 collisions per rod (not counted by callgrind's total either way; compare totals at equal arguments).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "microbed/engine.hpp"

int main(int argc, char** argv) {
  using namespace microbed;
  const unsigned long long n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1'000'000ULL;
  Params p = scenario::paper_default();
  if (argc > 2) p.n = std::atoi(argv[2]);
  if (argc > 3) p.gamma = std::atof(argv[3]);
  if (argc > 4) p.law = parse_law(argv[4]).value_or(Law::Vdrc);
  Engine e(p);
  e.advance_collisions(static_cast<std::uint64_t>(p.n) * 2000);
  e.reset_counters();
  e.advance_collisions(n);
  const auto& c = e.counters();
  std::printf(
      "N %d Γ %g %s: collisions %llu (pair %llu plate %llu stack %llu), search steps %llu, t = %.3f cycles\n",
      p.n, p.gamma, std::string(law_name(p.law)).c_str(), static_cast<unsigned long long>(c.collisions),
      static_cast<unsigned long long>(c.pair), static_cast<unsigned long long>(c.plate),
      static_cast<unsigned long long>(c.stack), static_cast<unsigned long long>(c.search_steps),
      e.time_cycles());
  return 0;
}
