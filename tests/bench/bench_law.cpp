// The cost of one r(v): a law evaluated EVALS times at impact speeds log-uniform over 1e-7 ... 10 v_c, for
// callgrind (instructions per evaluation = the difference of two runs over the difference of EVALS):
//   valgrind --tool=callgrind build/release/tests/bench/microbed_bench_law LAW EVALS
// LAW is a law's name; `table` is a table sampled from VDRC's formula, 25 rows a decade over the same range.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "microbed/laws.hpp"

using namespace microbed;

int main(int argc, char** argv) {
  if (argc < 3 || !parse_law(argv[1])) {
    std::fprintf(stderr, "usage: microbed_bench_law LAW EVALS\n");
    return 2;
  }
  const long n = std::atol(argv[2]);
  Params p;
  p.law = *parse_law(argv[1]);
  if (p.law == Law::Random) {
    p.r_pdf_edges = {0.8, 1.0};
    p.r_pdf_density = {5.0};
  }
  if (p.law == Law::Table)
    for (int k = 0; k <= 200; ++k) {
      const double x = std::pow(10.0, -7.0 + k / 25.0);
      p.r_table_v.push_back(x * p.vc());
      p.r_table_r.push_back(x < 1 ? 1 - (1 - p.eps) * std::pow(x, 0.2) : p.eps);
    }
  const RestitutionLaw law(p);
  Rng speeds(5), rng(1);
  std::vector<double> v(1 << 16);
  for (double& x : v) x = p.vc() * std::pow(10.0, -7.0 + 8.0 * speeds.uniform());
  double sum = 0;
  for (long i = 0; i < n; ++i) sum += law(v[static_cast<std::size_t>(i) & 0xffff], rng);
  std::printf("%ld evaluations of %s, sum of r %.17g\n", n, argv[1], sum);
}
