// `microbed bench`: collisions per second of the event loop, one core, per case (docs/PERFORMANCE.md).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "microbed/app/cli.hpp"
#include "microbed/app/commands.hpp"
#include "microbed/engine.hpp"

namespace microbed {

namespace {
struct Case {
  std::string name;
  Params p;
};

nlohmann::json run_case(const Case& c, double seconds, int repeat) {
  Engine e(c.p);
  // Warm up a little so the column is in its steady state, then time the event loop alone.
  // (capped so the largest columns start timing within seconds; their cost per event is what is measured)
  e.advance_collisions(std::min<std::uint64_t>(static_cast<std::uint64_t>(c.p.n) * 2000, 5'000'000));
  e.reset_counters();
  // `repeat` timed segments of `seconds` each, one after the other on the same column: the spread of their
  // rates is the machine's scatter (a shared machine's other load), their median a steadier figure.
  std::vector<double> rates;
  double wall = 0;
  const std::uint64_t chunk = 100000;
  for (int seg = 0; seg < repeat; ++seg) {
    const std::uint64_t c0 = e.counters().collisions;
    const auto t0 = std::chrono::steady_clock::now();
    double w = 0;
    while (w < seconds) {
      e.advance_collisions(chunk);
      w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    wall += w;
    rates.push_back(static_cast<double>(e.counters().collisions - c0) / w);
  }
  const auto& k = e.counters();
  nlohmann::json j;
  j["name"] = c.name;
  j["n"] = c.p.n;
  j["law"] = std::string(law_name(c.p.law));
  j["gamma"] = c.p.gamma;
  j["g_scale"] = c.p.g_scale;
  j["collisions"] = k.collisions;
  j["wall_s"] = wall;
  j["collisions_per_s"] = k.collisions / wall;
  j["pair_fraction"] = k.collisions ? double(k.pair) / k.collisions : 0.0;
  j["plate_fraction"] = k.collisions ? double(k.plate) / k.collisions : 0.0;
  j["search_steps_per_plate_event"] = k.plate + k.stack ? double(k.search_steps) / (k.plate + k.stack) : 0.0;
  j["tc_elastic_fraction"] = k.collisions ? double(k.tc_elastic) / k.collisions : 0.0;
  j["stack_fraction"] = k.collisions ? double(k.stack) / k.collisions : 0.0;
  j["lookahead_fraction_of_pairs"] = k.pair ? double(k.lookahead) / k.pair : 0.0;
  j["events_per_collision"] = k.collisions ? double(k.events) / k.collisions : 0.0;
  j["resting_fraction_of_rods"] = double(e.n_resting()) / c.p.n;
  std::vector<double> sorted = rates;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t m = sorted.size();
  j["segments"] = repeat;
  j["segment_collisions_per_s"] = rates;
  j["collisions_per_s_median"] = m % 2 ? sorted[m / 2] : 0.5 * (sorted[m / 2 - 1] + sorted[m / 2]);
  j["collisions_per_s_min"] = sorted.front();
  j["collisions_per_s_max"] = sorted.back();
  return j;
}
}  // namespace

int bench_main(int argc, char** argv) {
  CLI::App app{"microbed bench: collisions per second of the engine, one core, per case", "microbed bench"};
  bool json = false;
  double seconds = 2.0;
  std::string only;
  int repeat = 1;
  app.add_flag("--json", json, "print one JSON object with a `cases` list");
  app.add_option(
      "--repeat", repeat,
      "timed segments of --seconds per case, one after the other (default 1); the table then shows "
      "their median and range, the JSON every segment's rate");
  app.add_option("--seconds", seconds, "wall time per case, s (default 2)")->check(CLI::PositiveNumber);
  app.add_option("--case", only, "run only the cases whose name contains this text");
  if (auto rc = cli::parse(app, argc, argv, "bench")) return *rc;
  return cli::guarded_main("bench", [&] {
    if (!std::isfinite(seconds) || seconds <= 0 || seconds > 3600)
      throw cli::UsageError(fmt::format("--seconds {}: must be a number in (0, 3600]", seconds));
    if (repeat < 1 || repeat > 1000)
      throw cli::UsageError(fmt::format("--repeat {}: must be a whole number in [1, 1000]", repeat));
    std::vector<Case> cases;
    cases.push_back({"paper-default", scenario::paper_default()});
    Params constant = scenario::paper_default();
    constant.law = Law::Crc;
    constant.g_scale = 1;
    cases.push_back({std::string(law_name(Law::Crc)) + "-g", constant});
    cases.push_back({"hard-regime", scenario::hard_regime()});
    // The measured law at the paper's default: a table of VDRC's formula, 25 rows a decade from 1e-7 v_c to
    // 10 v_c (its cost per collision against paper-default's, docs/PERFORMANCE.md).
    Params tab = scenario::paper_default();
    tab.law = Law::Table;
    tab.r_table = "eq1-sampled";
    for (int k = 0; k <= 200; ++k) {
      const double x = std::pow(10.0, -7.0 + k / 25.0);
      tab.r_table_v.push_back(x * tab.vc());
      tab.r_table_r.push_back(x < 1 ? 1 - (1 - tab.eps) * std::pow(x, 0.2) : tab.eps);
    }
    cases.push_back({std::string(law_name(Law::Table)) + "-eq1", tab});
    for (int n : {1, 10, 30, 100, 1000, 10000, 100000, 1000000}) {
      Params p = scenario::paper_default();
      p.n = n;
      p.gamma = 50;  // fluidised for every N listed here at 1e-4 g
      cases.push_back({fmt::format("n{}", n), p});
    }
    std::string names;
    bool any = false;
    for (const auto& c : cases) {
      names += (names.empty() ? "" : ", ") + c.name;
      any = any || only.empty() || c.name.find(only) != std::string::npos;
    }
    if (!any) throw cli::UsageError(fmt::format("--case '{}': matches no case; cases: {}", only, names));
    nlohmann::json out;
    out["cases"] = nlohmann::json::array();
    if (!json) {
      std::printf("%-16s %8s %-6s %6s %8s %12s %8s %14s", "case", "N", "law", "Γ", "g/g0", "collisions",
                  "wall_s", "collisions/s");
      if (repeat > 1) std::printf(" %14s %23s", "median", "min - max");
      std::printf("\n");
    }
    for (const auto& c : cases) {
      if (!only.empty() && c.name.find(only) == std::string::npos) continue;
      auto j = run_case(c, seconds, repeat);
      if (!json) {
        std::printf("%-16s %8d %-6s %6g %8g %12llu %8.2f %14.4g", c.name.c_str(), c.p.n,
                    std::string(law_name(c.p.law)).c_str(), c.p.gamma, c.p.g_scale,
                    static_cast<unsigned long long>(j["collisions"].get<std::uint64_t>()),
                    j["wall_s"].get<double>(), j["collisions_per_s"].get<double>());
        if (repeat > 1)
          std::printf(" %14.4g %11.4g - %9.4g", j["collisions_per_s_median"].get<double>(),
                      j["collisions_per_s_min"].get<double>(), j["collisions_per_s_max"].get<double>());
        std::printf("\n");
        std::fflush(stdout);
      }
      out["cases"].push_back(j);
    }
    if (json) std::printf("%s\n", out.dump().c_str());
    return 0;
  });
}

}  // namespace microbed
