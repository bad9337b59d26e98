// `microbed bench`: collisions per second of the event loop (filled in by the performance work).
#include "microbed/bench.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "microbed/cli.hpp"
#include "microbed/engine.hpp"

namespace microbed {

namespace {
struct Case {
  std::string name;
  Params p;
};

nlohmann::json run_case(const Case& c, double seconds) {
  Engine e(c.p);
  // Warm up a little so the column is in its steady state, then time the event loop alone.
  // (capped so the largest columns start timing within seconds; their cost per event is what is measured)
  e.advance_collisions(std::min<std::uint64_t>(static_cast<std::uint64_t>(c.p.n) * 2000, 5'000'000));
  e.reset_counters();
  const auto t0 = std::chrono::steady_clock::now();
  double wall = 0;
  std::uint64_t chunk = 100000;
  while (wall < seconds) {
    e.advance_collisions(chunk);
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
  return j;
}
}  // namespace

int bench_main(int argc, char** argv) {
  CLI::App app{"microbed bench: collisions per second of the engine, one core, per case", "microbed bench"};
  bool json = false;
  double seconds = 2.0;
  std::string only;
  app.add_flag("--json", json, "print one JSON object with a `cases` list");
  app.add_option("--seconds", seconds, "wall time per case, s (default 2)")->check(CLI::PositiveNumber);
  app.add_option("--case", only, "run only the cases whose name contains this text");
  if (auto rc = cli::parse(app, argc, argv, "bench")) return *rc;
  return cli::guarded_main("bench", [&] {
    if (!std::isfinite(seconds) || seconds <= 0 || seconds > 3600)
      throw cli::UsageError(fmt::format("--seconds {}: must be a number in (0, 3600]", seconds));
    std::vector<Case> cases;
    cases.push_back({"paper-default", scenario::paper_default()});
    Params crc = scenario::paper_default();
    crc.law = Law::Crc;
    crc.g_scale = 1;
    cases.push_back({"crc-g", crc});
    cases.push_back({"hard-regime", scenario::hard_regime()});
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
    if (!json) std::printf("%-16s %8s %-6s %6s %8s %12s %8s %14s\n", "case", "N", "law", "Γ", "g/g0", "collisions",
                           "wall_s", "collisions/s");
    for (const auto& c : cases) {
      if (!only.empty() && c.name.find(only) == std::string::npos) continue;
      auto j = run_case(c, seconds);
      if (!json)
        std::printf("%-16s %8d %-6s %6g %8g %12llu %8.2f %14.4g\n", c.name.c_str(), c.p.n,
                    std::string(law_name(c.p.law)).c_str(), c.p.gamma, c.p.g_scale,
                    static_cast<unsigned long long>(j["collisions"].get<std::uint64_t>()), j["wall_s"].get<double>(),
                    j["collisions_per_s"].get<double>());
      out["cases"].push_back(j);
    }
    if (json) std::printf("%s\n", out.dump().c_str());
    return 0;
  });
}

}  // namespace microbed
