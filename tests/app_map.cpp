// The (Γ, g) map (src/study/map.cpp): the plan (grids, validation, the per-point and per-shard commands),
// the aggregation over seeds, the CSV's columns, and the regime rules, on made-up inputs at each rule's
// edge and on real runs whose regime is known.
#include <doctest/doctest.h>

#include <cmath>
#include <set>

#include "microbed/app/cli.hpp"
#include "microbed/app/commands.hpp"
#include "microbed/map.hpp"
#include "microbed/run.hpp"

using namespace microbed;
using namespace microbed::study;
using nlohmann::json;

namespace {

// Parse a `microbed map` argument list (argv[0] = "map") into MapArgs, as map_main does.
MapArgs parse_map_args(std::vector<std::string> args) {
  CLI::App app{"test", "map"};
  MapArgs a;
  add_map_options(app, a);
  std::string out, shard;
  int jobs = 0;
  app.add_option("--out", out);
  app.add_option("--shard", shard);
  app.add_option("--jobs,-j", jobs);
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return a;
}

json record(const std::string& law, int n, double gamma, double g, int seed, json result) {
  json r;
  r["index"] = 0;
  r["hash"] = "x";
  r["grid"] = {{"law", law},
               {"n", std::to_string(n)},
               {"gamma", format_number(gamma)},
               {"g-scale", format_number(g)},
               {"seed", std::to_string(seed)}};
  r["result"] = std::move(result);
  return r;
}

}  // namespace

TEST_CASE("map plan: the default grid is 16 Γ x 9 g x 2 laws x 4 seeds = 1152 paper-protocol runs") {
  const MapPlan p = plan_map(MapArgs{});
  CHECK(p.points.size() == 1152);
  REQUIRE(p.grid.gammas.size() == 16);
  CHECK(p.grid.gammas.front() == 1.5);
  CHECK(p.grid.gammas.back() == 50);
  REQUIRE(p.grid.g_scales.size() == 9);
  CHECK(p.grid.g_scales.front() == 1e-4);
  CHECK(p.grid.g_scales.back() == 1);
  CHECK(std::fabs(p.grid.g_scales[4] - 1e-2) <= 1e-12 * 1e-2);  // relative: log-spaced, round-off of pow
  CHECK(p.grid.laws == std::vector<std::string>{"crc", "vdrc"});
  CHECK(p.grid.ns == std::vector<int>{10});
  CHECK(p.grid.seeds == std::vector<std::uint64_t>{1, 2, 3, 4});
  const Params paper;
  CHECK(p.base.cycles == paper.cycles);
  CHECK(p.base.warmup == paper.warmup);
  // Seed fastest, then g, then Γ: a cell's seeds are neighbours.
  CHECK(p.points[0].label() == "law=crc n=10 gamma=1.5 g-scale=0.0001 seed=1");
  CHECK(p.points[3].params.seed == 4);
  CHECK(p.points[4].params.g_scale == p.grid.g_scales[1]);
  CHECK(p.points[1151].params.law == Law::Vdrc);
  std::set<std::string> hashes;
  for (const auto& pt : p.points) hashes.insert(pt.hash);
  CHECK(hashes.size() == 1152);
  // The hash includes the map's tag: a sweep point of the same parameters is a different record.
  CHECK(p.points[0].hash == point_hash(p.points[0].params, MapPlan::kTag));
  CHECK(p.points[0].hash != point_hash(p.points[0].params));
}

TEST_CASE("map plan: --quick is >= 4 Γ with 10, >= 3 g with 1 and 1e-4, 2 laws, short statistics") {
  MapArgs a;
  a.quick = true;
  const MapPlan p = plan_map(a);
  CHECK(p.grid.gammas.size() >= 4);
  CHECK(std::count(p.grid.gammas.begin(), p.grid.gammas.end(), 10.0) == 1);
  CHECK(p.grid.g_scales.size() >= 3);
  CHECK(std::count(p.grid.g_scales.begin(), p.grid.g_scales.end(), 1.0) == 1);
  CHECK(std::count(p.grid.g_scales.begin(), p.grid.g_scales.end(), 1e-4) == 1);
  CHECK(p.grid.laws.size() == 2);
  CHECK(p.base.cycles == 500);
  CHECK(p.base.warmup == 3000);
  // Options given win over --quick's.
  const MapPlan q =
      plan_map(parse_map_args({"map", "--quick", "--cycles", "800", "--seeds", "3", "--gammas", "10"}));
  CHECK(q.base.cycles == 800);
  CHECK(q.base.warmup == 3000);
  CHECK(q.grid.seeds.size() == 3);
  CHECK(q.grid.gammas == std::vector<double>{10});
}

TEST_CASE("map plan: grid lists in any order are sorted") {
  const MapPlan p = plan_map(parse_map_args(
      {"map", "--gammas", "30,3,10", "--g-scales", "1,1e-4,log:1e-3:1e-2:2", "--ns", "30,10"}));
  CHECK(p.grid.gammas == std::vector<double>{3, 10, 30});
  CHECK(p.grid.g_scales == std::vector<double>{1e-4, 1e-3, 1e-2, 1});
  CHECK(p.grid.ns == std::vector<int>{10, 30});
  // The same grid given in increasing order is the same plan, point for point.
  const MapPlan q = plan_map(
      parse_map_args({"map", "--gammas", "3,10,30", "--g-scales", "1e-4,1e-3,1e-2,1", "--ns", "10,30"}));
  CHECK(p.grid.gammas == q.grid.gammas);
  CHECK(p.grid.g_scales == q.grid.g_scales);
  CHECK(p.grid.ns == q.grid.ns);
}

TEST_CASE("map plan: bad grids and grid quantities given as run options are refused, naming the value") {
  struct Bad {
    std::vector<std::string> args;
    const char* says;
  };
  const Bad bad[] = {
      {{"map", "--gammas", ""}, "--gammas '': empty list"},
      {{"map", "--gammas", "2,2"}, "--gammas '2,2': 2 is given twice"},
      {{"map", "--gammas", "3,5,3"}, "3 is given twice"},
      {{"map", "--gammas", "0,1"}, "every Γ must be > 0 (got 0)"},
      {{"map", "--g-scales", "0"}, "(0, 1e3]"},
      {{"map", "--g-scales", "1e-4,2000"}, "(got 2000)"},
      {{"map", "--g-scales", "1e-2,1,1e-2"}, "0.01 is given twice"},
      {{"map", "--laws", "crc,foo"}, "'foo' is not a law"},
      {{"map", "--laws", "random"}, "'random' is not a law"},
      {{"map", "--laws", "crc,crc"}, "given twice"},
      {{"map", "--laws", ""}, "--laws ''"},
      {{"map", "--ns", "0"}, "every N must be an integer"},
      {{"map", "--ns", "10,2.5"}, "every N must be an integer"},
      {{"map", "--gamma", "5"}, "use --gammas"},
      {{"map", "--g-scale", "1"}, "use --g-scales"},
      {{"map", "--law", "crc"}, "use --laws"},
      {{"map", "--n", "30"}, "use --ns"},
      {{"map", "--seed", "2"}, "use --seeds"},
      {{"map", "--cycles", "-1"}, "cycles"},
  };
  for (const auto& b : bad) {
    INFO(b.args[1] << " " << b.args[2]);
    CHECK_THROWS_WITH_AS(plan_map(parse_map_args(b.args)), doctest::Contains(b.says), cli::UsageError);
  }
  CHECK_THROWS_AS(parse_map_args({"map", "--seeds", "0"}), CLI::ParseError);
  CHECK_THROWS_AS(parse_map_args({"map", "--seeds", "two"}), CLI::ParseError);
}

TEST_CASE("map plan: the shard and point commands rebuild the same points") {
  const MapPlan p =
      plan_map(parse_map_args({"map", "--quick", "--laws", "vdrc", "--ns", "10,30", "--contact", "elastic"}));
  CHECK(p.points.size() == 1 * 2 * 4 * 3 * 2);
  // A shard command parsed again gives the same plan (the same hashes in the same order).
  std::vector<std::string> cmd = p.shard_command(Shard{2, 5}, "/tmp/x", 1);
  REQUIRE(cmd.front() == "map");
  CHECK(std::find(cmd.begin(), cmd.end(), "2/5") != cmd.end());
  const MapPlan again = plan_map(parse_map_args(cmd));
  REQUIRE(again.points.size() == p.points.size());
  for (std::size_t i = 0; i < p.points.size(); ++i) CHECK(again.points[i].hash == p.points[i].hash);
  // A point command is a `run` of exactly that point's parameters.
  for (const SweepPoint* pt : {&p.points.front(), &p.points[17], &p.points.back()}) {
    std::vector<std::string> rc = p.point_command(*pt);
    REQUIRE(rc.front() == "run");
    CLI::App app{"run"};
    cli::RunArgs ra;
    cli::add_run_options(app, ra);
    std::vector<char*> argv;
    for (auto& s : rc) argv.push_back(s.data());
    app.parse(static_cast<int>(argv.size()), argv.data());
    CHECK(point_hash(cli::resolve(ra), MapPlan::kTag) == pt->hash);
  }
}

TEST_CASE("map regimes: each rule at its edge, in order") {
  RegimeInput in;
  in.lambda = 2.5;
  CHECK(classify_regime(in) == "fluidised");
  in.lambda = kCondensedLambda;
  CHECK(classify_regime(in) == "fluidised");
  in.lambda = std::nextafter(kCondensedLambda, 0.0);
  CHECK(classify_regime(in) == "condensed");
  in.lambda = kLockedLambda;
  CHECK(classify_regime(in) == "condensed");
  in.lambda = 0.5 * kLockedLambda;
  CHECK(classify_regime(in) == "locked");
  in.lambda = 3;
  in.contact_time_fraction = 0.5;
  CHECK(classify_regime(in) == "fluidised");
  in.contact_time_fraction = 0.51;
  CHECK(classify_regime(in) == "locked");
  in.tc_elastic_fraction = 0.21;  // the guard comes first: a guard-set column says nothing about the law
  CHECK(classify_regime(in) == "guard-set");
  in.tc_elastic_fraction = 0.2;
  CHECK(classify_regime(in) == "locked");
  in.contact_time_fraction = 0;
  in.guard_dissipation_fraction = 0.6;
  CHECK(classify_regime(in) == "guard-set");
  in.guard_dissipation_fraction = 0.5;
  CHECK(classify_regime(in) == "fluidised");
  in.guard_dissipation_fraction = NAN;  // not reported by the engine: ignored
  CHECK(classify_regime(in) == "fluidised");
  in.lambda = NAN;  // no λ (no sample): not called fluidised
  CHECK(classify_regime(in) == "condensed");
}

TEST_CASE(
    "map rows: seed means, standard errors, one-seed errors, the guard's share when present, grid order") {
  MapGrid g;
  g.laws = {"crc", "vdrc"};
  g.ns = {10};
  g.gammas = {3, 10};
  g.g_scales = {1e-4, 1};
  g.seeds = {1, 2};
  std::vector<json> recs;
  recs.push_back(record("vdrc", 10, 10, 1e-4, 1,
                        {{"lambda", 4.0},
                         {"lambda_err", 0.3},
                         {"zbar", 2.0},
                         {"tau_d_f", 10.0},
                         {"tc_elastic_fraction", 0.0},
                         {"contact_time_fraction", 0.1},
                         {"guard_dissipation_fraction", 0.125}}));
  recs.push_back(record("vdrc", 10, 10, 1e-4, 2,
                        {{"lambda", 6.0},
                         {"lambda_err", 0.3},
                         {"zbar", 3.0},
                         {"tau_d_f", 12.0},
                         {"tc_elastic_fraction", 0.1},
                         {"contact_time_fraction", 0.3},
                         {"guard_dissipation_fraction", 0.375}}));
  recs.push_back(record("crc", 10, 3, 1, 1,
                        {{"lambda", 0.5},
                         {"lambda_err", 0.05},
                         {"zbar", 0.4},
                         {"zbar_err", 0.01},
                         {"tau_d_f", 2.0},
                         {"tau_d_f_err", 0.2},
                         {"tc_elastic_fraction", 0.0},
                         {"contact_time_fraction", 0.0}}));
  recs.push_back(record("crc", 30, 3, 1, 1, {{"lambda", 9.0}}));    // N not in the grid: ignored
  recs.push_back(record("bizon", 10, 3, 1, 1, {{"lambda", 9.0}}));  // law not in the grid: ignored
  const auto rows = map_rows(g, recs);
  REQUIRE(rows.size() == 2);
  // Grid order: crc before vdrc.
  CHECK(rows[0].law == "crc");
  CHECK(rows[0].seeds == 1);
  CHECK(rows[0].lambda_err == 0.05);  // one seed: the run's own error
  CHECK(rows[0].regime == "condensed");
  CHECK(std::isnan(rows[0].guard_dissipation_fraction));
  CHECK(rows[1].law == "vdrc");
  CHECK(rows[1].seeds == 2);
  CHECK(rows[1].lambda == 5.0);
  CHECK(rows[1].lambda_err == doctest::Approx(1.0));  // sd(4, 6) / sqrt(2)
  CHECK(rows[1].zbar_err == doctest::Approx(0.5));
  CHECK(rows[1].tc_elastic_fraction == doctest::Approx(0.05));
  CHECK(rows[1].contact_time_fraction == doctest::Approx(0.2));
  CHECK(rows[1].guard_dissipation_fraction == 0.25);
  CHECK(rows[1].regime == "fluidised");
  const std::string csv = map_csv(rows);
  CHECK(csv.substr(0, csv.find('\n')) ==
        "law,n,gamma,g_scale,lambda,lambda_err,zbar,zbar_err,tau_d_f,tau_d_f_err,tc_elastic_fraction,"
        "contact_time_fraction,guard_dissipation_fraction,regime,seeds");
  CHECK(csv.find("\ncrc,10,3,1,0.5,0.05,0.4,0.01,2,0.2,0,0,,condensed,1\n") != std::string::npos);
  CHECK(csv.find("\nvdrc,10,10,0.0001,5,1,2.5,0.5,11,1,0.05,0.2,0.25,fluidised,2\n") != std::string::npos);
}

TEST_CASE("map regimes on real runs whose regime is known") {
  // Short runs (the map's --quick statistics): the regimes are far from their rules' edges here.
  auto regime_of = [](Params p) {
    p.cycles = 500;
    p.warmup = 3000;
    const RunResult r = run_protocol(p);
    const json j = r.to_json();
    RegimeInput in;
    in.lambda = r.lambda;
    in.tc_elastic_fraction = r.tc_elastic_fraction;
    in.contact_time_fraction = r.contact_time_fraction;
    in.guard_dissipation_fraction =
        j.contains("guard_dissipation_fraction") && j["guard_dissipation_fraction"].is_number()
            ? j["guard_dissipation_fraction"].get<double>()
            : NAN;
    INFO("λ = " << r.lambda << ", TC-flagged " << r.tc_elastic_fraction << ", resting time "
                << r.contact_time_fraction << ", guard's dissipation share "
                << in.guard_dissipation_fraction);
    return classify_regime(in);
  };
  Params p;
  p.n = 10;
  SUBCASE("fluidised: CRC, N = 10, Γ = 10 at g (λ ≈ 2.5, the CRC master curve's plateau)") {
    p.law = Law::Crc;
    p.gamma = 10;
    p.g_scale = 1;
    CHECK(regime_of(p) == "fluidised");
  }
  SUBCASE("fluidised: VDRC, N = 10, Γ = 10 at 1e-4 g (λ ≈ 4.7)") {
    p.law = Law::Vdrc;
    p.gamma = 10;
    p.g_scale = 1e-4;
    CHECK(regime_of(p) == "fluidised");
  }
  SUBCASE("locked: Γ = 0.5 < 1, the plate never pulls away faster than g, the column rides it") {
    p.law = Law::Crc;
    p.gamma = 0.5;
    p.g_scale = 1;
    cli::apply_option(p, "contact", "merge");
    CHECK(regime_of(p) == "locked");  // λ = 0, 100 % of the rod-time resting
  }
  // The contact model and t_c are named: the regimes below are what the guard and merge make of them.
  cli::apply_option(p, "contact", "merge");
  cli::apply_option(p, "tc", "1e-5");
  SUBCASE("condensed: CRC, N = 10, Γ = 1.5 at 1e-4 g, below the condensed-to-fluidised crossover") {
    p.law = Law::Crc;
    p.gamma = 1.5;
    p.g_scale = 1e-4;
    CHECK(regime_of(p) == "condensed");  // λ ≈ 0.10 (seeds 1-3), 10 % TC-flagged, 8 % resting
  }
  SUBCASE("guard-set: the same column at g with t_c fixed at 1e-5 s") {
    p.law = Law::Crc;
    p.gamma = 1.5;
    p.g_scale = 1;
    CHECK(regime_of(p) == "guard-set");  // 43 % of the collisions TC-flagged
  }
  SUBCASE("guard-set: N = 30, Γ = 1.5 at 1e-4 g (fig 7's left-out point)") {
    p.law = Law::Crc;
    p.n = 30;
    p.gamma = 1.5;
    p.g_scale = 1e-4;
    CHECK(regime_of(p) == "guard-set");  // 67 % TC-flagged
  }
}
