// microbed_reference_table: λ, Z̄, τ_D f and P_diss with errors at the reference points, computed by the
// reference engine (reference_engine.hpp), one run per seed; the error of each value is the scatter over the
// seeds / sqrt(seeds). Also records, per point, the engine's contact_time_fraction and tc_elastic_fraction
// from one short run (how fluidised the point is: the reference has no resting contact and no clusters).
// scripts/reference-table runs it and writes tests/data/reference_table.csv; docs/TESTING.md.
//
//   microbed_reference_table [--seeds S] [--cycles T] [--warmup W] [--only NAME] > table.csv
// (by default each point's own seeds and cycles, reference_points.hpp)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "microbed/run.hpp"
#include "reference_engine.hpp"
#include "reference_points.hpp"

using namespace microbed;

namespace {
struct Stat {
  std::vector<double> x;
  double mean() const {
    double s = 0;
    for (double v : x) s += v;
    return s / static_cast<double>(x.size());
  }
  double err() const {  // standard error of the mean from the scatter over seeds
    const double m = mean();
    double s = 0;
    for (double v : x) s += (v - m) * (v - m);
    return std::sqrt(s / static_cast<double>(x.size() - 1) / static_cast<double>(x.size()));
  }
};

int usage(const char* msg) {
  std::fprintf(stderr,
               "microbed_reference_table: %s (usage: [--seeds S >= 2] [--cycles T > 0] [--warmup W >= 0] "
               "[--only NAME])\n",
               msg);
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  int seeds = 0;  // 0: each point's own (reference_points.hpp)
  double cycles = 0, warmup = reference::kWarmup;
  std::string only;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&]() -> const char* { return k + 1 < argc ? argv[++k] : nullptr; };
    const char* v =
        (a == "--seeds" || a == "--cycles" || a == "--warmup" || a == "--only") ? value() : nullptr;
    if (a == "--seeds" && v) {
      seeds = std::atoi(v);
      if (seeds < 2) return usage(("--seeds " + std::string(v) + ": needs an integer >= 2").c_str());
    } else if (a == "--cycles" && v) {
      cycles = std::atof(v);
      if (!(cycles > 0)) return usage(("--cycles " + std::string(v) + ": needs a number > 0").c_str());
    } else if (a == "--warmup" && v) {
      warmup = std::atof(v);
      if (!(warmup >= 0)) return usage(("--warmup " + std::string(v) + ": needs a number >= 0").c_str());
    } else if (a == "--only" && v) {
      only = v;
    } else {
      return usage(("unknown or incomplete argument " + a).c_str());
    }
  }
  std::printf(
      "name,law,n,g_scale,gamma,seeds,cycles,warmup,lambda,lambda_err,zbar,zbar_err,tau_d_f,tau_d_f_err,"
      "p_diss,p_diss_err,tc_fraction,engine_contact_time_fraction,engine_tc_elastic_fraction\n");
  for (const auto& pt : reference::kPoints) {
    if (!only.empty() && only != pt.name) continue;
    Stat lam, zb, tau, pd;
    double tc_frac = 0;
    const int n_seeds = seeds > 0 ? seeds : pt.seeds;
    const double n_cycles = cycles > 0 ? cycles : pt.cycles;
    for (int s = 1; s <= n_seeds; ++s) {
      Params p = reference::point_params(pt);
      p.seed = 1000 + s;  // seeds of their own (the engine's runs in the test use 1..S)
      p.cycles = n_cycles;
      p.warmup = warmup;
      const reference::RunResult r = reference::run_protocol(p);
      lam.x.push_back(static_cast<double>(r.lambda));
      zb.x.push_back(static_cast<double>(r.zbar));
      tau.x.push_back(static_cast<double>(r.tau_d_f));
      pd.x.push_back(static_cast<double>(r.power_diss));
      tc_frac += static_cast<double>(r.tc_elastic) / static_cast<double>(r.collisions) / n_seeds;
      std::fprintf(stderr, "%s seed %d: lambda %.5f zbar %.5f tau_d_f %.4f p_diss %.6g (%llu collisions)\n",
                   pt.name, s, lam.x.back(), zb.x.back(), tau.x.back(), pd.x.back(),
                   static_cast<unsigned long long>(r.collisions));
    }
    // The engine at this point, one short run: how much of it the guard and the contact model set.
    Params q = reference::point_params(pt);
    q.cycles = 200;
    const microbed::RunResult er = microbed::run_protocol(q);
    std::printf("%s,%s,%d,%g,%g,%d,%g,%g,%.8g,%.3g,%.8g,%.3g,%.8g,%.3g,%.8g,%.3g,%.3g,%.3g,%.3g\n", pt.name,
                std::string(law_name(pt.law)).c_str(), pt.n, pt.g_scale, pt.gamma, n_seeds, n_cycles, warmup,
                lam.mean(), lam.err(), zb.mean(), zb.err(), tau.mean(), tau.err(), pd.mean(), pd.err(),
                tc_frac, er.contact_time_fraction, er.tc_elastic_fraction);
    std::fflush(stdout);
  }
  return 0;
}
