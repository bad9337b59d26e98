// A standalone event-loop benchmark for callgrind: a fixed number of collisions of the paper's default
// case, so instruction counts are repeatable: valgrind --tool=callgrind build/release/tests/bench/microbed_bench_engine
#include <cstdio>
#include <cstdlib>

#include "microbed/engine.hpp"

int main(int argc, char** argv) {
  const unsigned long long n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 2'000'000ULL;
  microbed::Engine e(microbed::scenario::paper_default());
  e.advance_collisions(n);
  std::printf("collisions %llu, t = %.6f cycles, E = %.9g\n", static_cast<unsigned long long>(e.counters().collisions),
              e.time_cycles(), e.energy());
  return 0;
}
