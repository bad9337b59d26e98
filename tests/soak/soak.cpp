// microbed_soak: a long run of the engine in validating mode across a grid of parameter points
// Not a unit test and not in CI: scripts/soak builds and runs it; docs/SOAK.md keeps its last
// result.
//
// Every point: Engine with validate = true (every invariant checked after every event: order of events,
// no overlap, no rod below the plate, finite state, energy ledger to 1e-9 relative), reset(seed), then
// events until the point's event budget or its wall-time cap is spent. Half-way a point is reconfigured
// to a neighbouring Γ with the same N (the path the dashboard uses when Γ is changed live). A
// ValidationError (or any other exception) is a violation: it is counted, printed with the point, and the
// point stops there. SIGINT/SIGTERM stops the soak early and still prints the summary of what was done
// (the points in progress are cut short), so a documented fraction of the budget can be reported.
//
// usage: microbed_soak [--events TOTAL] [--threads K] [--point-wall S] [--quick] [--verbose] [--out FILE]
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <numeric>
#include <string>
#include <thread>
#include <vector>

#include "microbed/engine.hpp"

using namespace microbed;

namespace {

// SIGINT/SIGTERM: finish (cut short) the points in progress, then print the summary of what was done.
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

struct Point {
  Params p;
  double gamma2;  // the Γ the point is reconfigured to half-way
};

struct Result {
  std::uint64_t events = 0, collisions = 0, tc_elastic = 0, search = 0;
  double worst_ledger = 0, sim_cycles = 0, wall = 0;
  bool violation = false, stalled = false, capped = false;
  std::string what;
};

std::string describe(const Params& p) {
  char b[256];
  std::snprintf(b, sizeof b, "N=%d law=%s r=%g gamma=%g g_scale=%g tc=%g contact=%s seed=%llu", p.n,
                std::string(law_name(p.law)).c_str(), p.r_c, p.gamma, p.g_scale, p.tc_s(),
                std::string(contact_name(p.contact)).c_str(), static_cast<unsigned long long>(p.seed));
  return b;
}

std::vector<Point> make_grid(bool quick) {
  const std::vector<double> gammas = quick ? std::vector<double>{0.5, 1.5, 10, 100}
                                           : std::vector<double>{0.5, 0.99, 1.01, 1.5, 3, 10, 30, 100};
  const std::vector<double> gs = {1, 1e-2, 1e-3, 1e-4};
  const std::vector<int> ns =
      quick ? std::vector<int>{1, 10, 100} : std::vector<int>{1, 2, 10, 30, 100, 1000};
  std::vector<Point> out;
  std::uint64_t seed = 1;
  for (int n : ns)
    for (double g : gs)
      for (double gam : gammas)
        for (Law law : kAllLaws) {
          Params p;
          p.n = n;
          p.law = law;
          p.gamma = gam;
          p.g_scale = g;
          // t_c: the default rule, scaled like the time unit sqrt(d/g), so every g sees the same guard.
          p.r_c = (seed % 3 == 0) ? 0.5 : 0.92;
          p.validate = true;
          p.seed = seed++;
          if (law == Law::Random) {  // a broad PDF of r on [0.5, 1], denser near 1
            p.r_pdf_edges = {0.5, 0.7, 0.9, 0.95, 1.0};
            p.r_pdf_density = {0.5, 1.0, 4.0, 6.0};
          }
          if (law == Law::Table) {  // a measured-looking r(v), falling from 1 at rest to 0.8 at 1 m/s
            p.r_table_v = {0, 0.01, 0.1, 1};
            p.r_table_r = {1, 0.97, 0.9, 0.8};
          }
          // Every fourth point uses the pure TC model instead of the default contact model (lasting).
          if (seed % 4 == 0) p.contact = Contact::Elastic;
          out.push_back({p, gam * 1.3});
        }
  return out;
}

Result run_point(const Point& pt, std::uint64_t budget, double wall_cap) {
  Result r;
  const auto t0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::uint64_t done = 0;
  try {
    Engine e(pt.p);
    bool switched = false;
    for (;;) {
      if (!switched && done >= budget / 2) {
        r.worst_ledger = std::max(r.worst_ledger, e.worst_ledger_error());
        const auto& c = e.counters();
        r.collisions += c.collisions;
        r.tc_elastic += c.tc_elastic;
        r.search += c.search_steps;
        Params q = pt.p;
        q.gamma = pt.gamma2;
        e.reconfigure(q);  // same N: rods keep their state; counters and the ledger restart
        switched = true;
      }
      if (done >= budget) break;
      if ((done & 0xfff) == 0 && (wall() > wall_cap || g_stop)) {
        r.capped = true;
        break;
      }
      if (e.step() == EventKind::None) {
        // Nothing can happen any more (a resting column below Γ = 1): move the clock on and stop.
        e.advance_to_cycles(e.time_cycles() + 10);
        e.check_invariants();
        r.stalled = true;
        break;
      }
      ++done;
    }
    const auto& c = e.counters();
    r.collisions += c.collisions;
    r.tc_elastic += c.tc_elastic;
    r.search += c.search_steps;
    r.worst_ledger = std::max(r.worst_ledger, e.worst_ledger_error());
    r.sim_cycles = e.time_cycles();
  } catch (const ValidationError& ex) {
    r.violation = true;
    r.what = std::string("ValidationError: ") + ex.what();
  } catch (const std::exception& ex) {
    r.violation = true;
    r.what = std::string("exception: ") + ex.what();
  }
  r.events = done;
  r.wall = wall();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  double total = 1e9, point_wall = 60;
  int threads = 2;
  bool quick = false, verbose = false;
  std::string out_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "microbed_soak: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--events")
      total = std::atof(next());
    else if (a == "--threads")
      threads = std::atoi(next());
    else if (a == "--point-wall")
      point_wall = std::atof(next());
    else if (a == "--quick")
      quick = true;
    else if (a == "--verbose")
      verbose = true;
    else if (a == "--out")
      out_path = next();
    else {
      std::fprintf(stderr,
                   "usage: microbed_soak [--events TOTAL] [--threads K] [--point-wall S] [--quick] "
                   "[--verbose] [--out FILE]\n");
      return 2;
    }
  }
  if (!(total >= 1) || threads < 1 || !(point_wall > 0)) {
    std::fprintf(stderr, "microbed_soak: bad arguments\n");
    return 2;
  }
  const auto grid = make_grid(quick);
  const auto budget = static_cast<std::uint64_t>(total / static_cast<double>(grid.size()));
  std::fprintf(stderr, "microbed_soak: %zu points, %llu events each (cap %g s), %d threads\n", grid.size(),
               static_cast<unsigned long long>(budget), point_wall, threads);
  size_t stride = 389;
  while (std::gcd(stride, grid.size()) != 1) ++stride;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::vector<Result> res(grid.size());
  std::atomic<size_t> next{0}, finished{0};
  std::mutex mu;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (;;) {
      if (g_stop) return;
      const size_t j = next++;
      if (j >= grid.size()) return;
      // A stride permutation of the grid, so a soak stopped early has covered all of it evenly.
      const size_t k = (j * stride) % grid.size();
      res[k] = run_point(grid[k], budget, point_wall);
      const size_t f = ++finished;
      std::lock_guard<std::mutex> lock(mu);
      if (res[k].violation)
        std::fprintf(stderr, "VIOLATION at point %zu (%s) after %llu events: %s\n", k,
                     describe(grid[k].p).c_str(), static_cast<unsigned long long>(res[k].events),
                     res[k].what.c_str());
      if (verbose)
        std::fprintf(stderr, "point %zu: %llu events, worst ledger %.3e, %.1f s%s%s: %s\n", k,
                     static_cast<unsigned long long>(res[k].events), res[k].worst_ledger, res[k].wall,
                     res[k].stalled ? ", quiescent" : "", res[k].capped ? ", capped" : "",
                     describe(grid[k].p).c_str());
      if (f % 25 == 0 || f == grid.size()) {
        const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::fprintf(stderr, "microbed_soak: %zu/%zu points, %.0f s\n", f, grid.size(), w);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  size_t started = 0;
  for (const auto& r : res) started += (r.events > 0 || r.violation || r.stalled);
  std::uint64_t events = 0, coll = 0, tce = 0, search = 0;
  int violations = 0, stalled = 0, capped = 0;
  double worst = 0;
  size_t worst_k = 0;
  for (size_t k = 0; k < res.size(); ++k) {
    events += res[k].events;
    coll += res[k].collisions;
    tce += res[k].tc_elastic;
    search += res[k].search;
    violations += res[k].violation;
    stalled += res[k].stalled;
    capped += res[k].capped;
    if (res[k].worst_ledger > worst) {
      worst = res[k].worst_ledger;
      worst_k = k;
    }
  }
  std::string s;
  char line[1024];
  auto add = [&](const char* fmt_, auto... xs) {
    std::snprintf(line, sizeof line, fmt_, xs...);
    s += line;
  };
  add("points:               %zu (Γ 0.5..100, g_scale 1..1e-4, N 1..1000, every law; %s grid)\n", grid.size(),
      quick ? "quick" : "full");
  add("events (validated):   %llu  (budget %llu per point, %.3g requested)\n", (unsigned long long)events,
      (unsigned long long)budget, total);
  add("collisions:           %llu  (TC-elastic %llu, search steps %llu)\n", (unsigned long long)coll,
      (unsigned long long)tce, (unsigned long long)search);
  add("points run:           %zu of %zu%s\n", started, grid.size(),
      g_stop ? " (stopped by a signal: the points in progress were cut short and count as capped)" : "");
  add("violations:           %d\n", violations);
  add("worst ledger error:   %.3e (relative) at point %zu: %s\n", worst, worst_k,
      describe(grid[worst_k].p).c_str());
  add("points stopped early: %d quiescent (nothing left to happen), %d at the wall cap of %g s\n", stalled,
      capped, point_wall);
  add("wall time:            %.0f s on %d threads (%.3g validated events/s per thread)\n", wall, threads,
      events / wall / threads);
  for (size_t k = 0; k < res.size(); ++k)
    if (res[k].violation)
      add("VIOLATION point %zu: %s: %s\n", k, describe(grid[k].p).c_str(), res[k].what.c_str());
  std::fputs(s.c_str(), stdout);
  if (!out_path.empty()) {
    if (std::FILE* f = std::fopen(out_path.c_str(), "w")) {
      std::fputs(s.c_str(), f);
      // The slowest points (events per wall second), for the record.
      std::fputs("\nper point: k events collisions worst_ledger wall_s flags params\n", f);
      for (size_t k = 0; k < res.size(); ++k)
        std::fprintf(f, "%zu %llu %llu %.3e %.2f %s%s%s %s\n", k, (unsigned long long)res[k].events,
                     (unsigned long long)res[k].collisions, res[k].worst_ledger, res[k].wall,
                     res[k].violation ? "V" : "-", res[k].stalled ? "Q" : "-", res[k].capped ? "C" : "-",
                     describe(grid[k].p).c_str());
      std::fclose(f);
    }
  }
  return violations ? 1 : 0;
}
