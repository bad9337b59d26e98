// `microbed map` and the map half of `microbed merge`: options, the run / --from / Slurm paths and
// what they print. The map itself (plan, points, folder, heat maps) is the core's (microbed/map.hpp).
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "microbed/app/cli.hpp"
#include "microbed/app/commands.hpp"
#include "microbed/app/slurm.hpp"
#include "microbed/compare.hpp"
#include "microbed/io.hpp"
#include "microbed/law_table.hpp"
#include "microbed/map.hpp"
#include "microbed/run.hpp"

namespace microbed::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
std::string join_args(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
  return s;
}
}  // namespace

// ---------------------------------------------------------------------------------------------
void add_map_options(CLI::App& app, MapArgs& a) {
  cli::add_run_options(app, a.run);
  // The grid quantities' run options stay (plan_map refuses them naming the grid option) but are not listed.
  for (const char* o : {"--n", "--law", "--gamma", "--g-scale", "--seed"}) app.get_option(o)->group("");
  auto list_opt = [&app](const char* name, std::string& value, bool& given, const std::string& help) {
    cli::add_noted_option(app, name, value, given, help)->type_name("LIST");
  };
  list_opt("--gammas", a.gammas, a.gammas_given,
           fmt::format("Γ grid, a list as in sweep (default {} = 16 values 1.5 ... 50)", kDefaultGammas));
  list_opt("--g-scales", a.g_scales, a.g_scales_given,
           fmt::format("g/g0 grid, each in (0, 1e3] (default {} = 9 values 1e-4 ... 1)", kDefaultGScales));
  list_opt("--laws", a.laws, a.laws_given,
           fmt::format("restitution laws, comma-separated: {} (default {}; table with --r-table FILE)",
                       law_names(", ", LawSet::Map), compare_example()));
  list_opt("--ns", a.ns, a.ns_given, "numbers of rods N, a list (default 10; 10,30 adds fig 7's N = 30)");
  app.add_option_function<std::string>(
         "--seeds",
         [&a](const std::string& s) {
           a.seeds_given = true;
           char* end = nullptr;
           const long k = std::strtol(s.c_str(), &end, 10);
           if (s.empty() || *end != '\0' || k < 1 || k > 1000)
             throw CLI::ValidationError("--seeds",
                                        fmt::format("'{}': must be an integer in 1..1000 (seeds 1..K)", s));
           a.seeds = static_cast<int>(k);
         },
         "K: seeds 1..K per point (default 4)")
      ->type_name("K");
  app.add_flag(
      "--quick", a.quick,
      fmt::format("coarse grid and short statistics for CI: Γ = {}, g/g0 = {}, seeds 1..2, --cycles 500 "
                  "--warmup 3000 (options given win)",
                  kQuickGammas, kQuickGScales));
}

int merge_map_main(const std::vector<std::string>& dirs, const std::string& out, bool allow_partial) {
  return cli::guarded_main("merge", [&]() -> int {
    cli::usable_out_file("--out", out);
    if (fs::path(out).extension() == ".jsonl")
      throw cli::UsageError(fmt::format("--out '{}': map folders merge into a CSV table (map.csv)", out));
    CollectedMap c = collect_map_folders(dirs, "merge");
    if (c.missing > 0 && !allow_partial) return 1;
    const auto rows = map_rows(c.grid, c.records);
    io::write_atomic(out, map_csv(rows));
    std::fprintf(stderr, "merge: %zu points of a map from %zu folders -> %zu rows in %s\n", c.records.size(),
                 dirs.size(), rows.size(), out.c_str());
    return 0;
  });
}

namespace {
// The SlurmJob of `microbed map`: each task runs this command line as its shard into OUT/shard-K (which
// writes map.json first); the merge step is `map --from` the shard folders into OUT (map.csv, PNGs).
SlurmJob map_slurm_job(const CLI::App& app, const SlurmArgs& sa, const std::string& out, int jobs,
                       std::size_t points) {
  SlurmJob job = sharded_slurm_job("map", app, {"from"}, out, jobs, points);
  std::error_code ec;
  const fs::path o = fs::absolute(out, ec).lexically_normal();
  std::vector<std::string> step = {"map", "--from", "{shards}", "--out", o.string()};
  if (sa.allow_partial) step.push_back("--allow-partial");
  job.merge_steps.push_back(step);
  job.table = (o / "map.csv").string();
  job.started_marker = "map.json";
  return job;
}
}  // namespace

namespace {

const char* kMapFooter = R"(
Every (law, N, Γ, g, seed) is a sweep point: DIR/points/ keeps each finished point (atomically), so rerunning
the same command resumes and reuses every finished point. --shard K/M runs the points with index % M == K-1
into its own folder; `microbed merge DIR_1 ... DIR_M --out FILE.csv` writes the map's table from the shard
folders and `microbed map --from DIR_1 ... DIR_M --out DIR` the whole map folder (CSV, PNGs, manifest).
--slurm-script FILE (--slurm-submit) writes (and submits) a Slurm job array of M shards (--slurm-tasks M)
and its merge step (`map --from` the shard folders into DIR) instead of running here; see docs/STUDY.md.
Regimes (guard-set, locked, condensed, fluidised) and every column: docs/STUDY.md.
Exit status: 0 done, 1 some point failed or is missing, 2 usage error, 130 interrupted (resumable).)";

// The options of `microbed map` besides the grid and the run options.
struct MapCmdArgs {
  MapArgs grid;
  std::string out, shard_text = "1/1";
  std::vector<std::string> from;
  int jobs = 0;
  bool quiet = false;
  SlurmArgs slurm;  // its --allow-partial serves --from too
  int jobs_in_force() const {
    return jobs > 0 ? jobs : static_cast<int>(std::thread::hardware_concurrency());
  }
};

void add_map_cmd_options(CLI::App& app, MapCmdArgs& a) {
  add_map_options(app, a.grid);
  app.add_option("--out", a.out,
                 "map folder: points/, map.json, map.csv, PNGs, manifest.json; resumes when it exists")
      ->required()
      ->type_name("DIR")
      ->check(cli::non_empty("a folder name"));
  add_shard_options(app, a.jobs, a.shard_text);
  app.add_option("--from", a.from, "build the map folder from these shard folders instead of running")
      ->type_name("DIR")
      ->expected(1, -1);
  app.add_flag("--quiet,-q", a.quiet, "no progress on stderr");
  add_slurm_options(app, a.slurm);
  app.get_option("--allow-partial")
      ->description("with --from, or in the Slurm merge step: write the map even when points are missing");
  app.footer(kMapFooter);
}

// `map --from DIR...`: the map folder from shard folders, nothing run.
int map_from(const MapCmdArgs& a, const std::string& command, const Plotters& plotters) {
  SlurmArgs rest = a.slurm;  // --allow-partial belongs to --from here; every other Slurm option does not
  rest.allow_partial = false;
  if (rest.active()) throw cli::UsageError("--from does not go with --slurm-script/--slurm-submit");
  check_slurm_args(rest);
  const MapArgs& g = a.grid;
  const bool grid_given = g.gammas_given || g.g_scales_given || g.laws_given || g.ns_given || g.seeds_given ||
                          g.quick || !g.run.given.empty() || g.run.preset_given || g.run.config_given ||
                          a.shard_text != "1/1";
  if (grid_given)
    throw cli::UsageError(
        "--from takes the grid and the run options from the shard folders: give only --from, "
        "--out, --allow-partial, --quiet");
  for (const auto& d : a.from)
    if (fs::weakly_canonical(d) == fs::weakly_canonical(a.out))
      throw cli::UsageError(fmt::format("--out '{}': must not be one of the --from folders", a.out));
  CollectedMap c = collect_map_folders(a.from, "map");
  if (c.missing > 0 && !a.slurm.allow_partial) return 1;
  cli::usable_out_dir("--out", a.out);
  const MapOutcome mo = write_map_folder(a.out, c.grid, c.base_params, c.records, command, plotters.heatmap,
                                         {{"from", a.from},
                                          {"points", c.records.size()},
                                          {"total_points", c.total},
                                          {"quick", c.plan.value("quick", false)}});
  if (!a.quiet)
    std::fprintf(stderr, "map: %zu points from %zu folders -> %zu rows, %zu PNGs in %s\n", c.records.size(),
                 a.from.size(), mo.rows, mo.pngs.size(), a.out.c_str());
  for (const auto& f : mo.png_failures) std::fprintf(stderr, "microbed map: PNG failed: %s\n", f.c_str());
  return mo.png_failures.empty() ? 0 : 1;
}

// DIR/map.json: the plan of this shard (written first: the Slurm merge step's "started" marker), with a
// note when DIR held another map.
void write_map_plan(const fs::path& dir, const MapPlan& plan, const Shard& shard,
                    const std::vector<SweepPoint>& mine, const std::string& command) {
  json m;
  m["command"] = command;
  m["version"] = MICROBED_VERSION;
  m["grid"] = plan.grid.to_json();
  m["quick"] = plan.quick;
  m["tag"] = MapPlan::kTag;
  m["base_params"] = params_to_json(plan.base);
  m["base_hash"] = plan.base_hash();
  m["fixed_args"] = plan.fixed_args;
  m["total_points"] = plan.points.size();
  m["shard"] = fmt::format("{}/{}", shard.k, shard.m);
  m["points"] = json::array();
  for (const auto& p : mine)
    m["points"].push_back({{"index", p.index}, {"hash", p.hash}, {"label", p.label()}});
  const fs::path mf = dir / "map.json";
  if (fs::exists(mf)) {
    json old;
    try {
      old = json::parse(io::read_file(mf));
    } catch (const std::exception&) {
    }
    if (old.value("base_hash", "") != m["base_hash"] || old.value("grid", json()) != m["grid"] ||
        old.value("shard", "") != m["shard"])
      std::fprintf(stderr,
                   "microbed map: note: %s held a different map (grid, shard or fixed options); its finished "
                   "points are reused only where every parameter matches\n",
                   dir.c_str());
  }
  io::write_atomic(mf, m.dump(2) + "\n");
}

// Runs this shard's points and, unsharded, writes the map folder's table, heat maps and manifest.
int map_run(const MapCmdArgs& a, const MapPlan& plan, const std::string& command, const Plotters& plotters) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const Shard shard = parse_shard(a.shard_text);
  std::vector<SweepPoint> mine;
  for (const auto& p : plan.points)
    if (in_shard(p.index, shard)) mine.push_back(p);
  cli::usable_out_dir("--out", a.out);
  const fs::path dir(a.out);
  write_map_plan(dir, plan, shard, mine, command);
  if (!a.quiet)
    std::fprintf(
        stderr,
        "map: %zu points (%zu laws x %zu N x %zu Γ x %zu g x %zu seeds), %zu in shard %d/%d, %d jobs\n",
        plan.points.size(), plan.grid.laws.size(), plan.grid.ns.size(), plan.grid.gammas.size(),
        plan.grid.g_scales.size(), plan.grid.seeds.size(), mine.size(), shard.k, shard.m, a.jobs_in_force());
  SweepOptions so;
  so.jobs = a.jobs;
  so.out = dir;
  so.quiet = a.quiet;
  so.label = "map";
  so.runner = map_point;
  const SweepOutcome res = run_sweep(mine, so);
  if (res.interrupted) {
    std::fprintf(
        stderr,
        "microbed map: interrupted; %zu of %zu points are finished; rerun the same command to resume\n",
        res.records.size(), mine.size());
    return 130;
  }
  for (const auto& e : res.errors) std::fprintf(stderr, "microbed map: %s\n", e.c_str());
  const double wall = std::chrono::duration<double>(clock::now() - t0).count();
  if (shard.m > 1) {
    if (!a.quiet)
      std::fprintf(
          stderr,
          "map: shard %d/%d: %zu computed, %zu reused, %zu failed in %.1f s; combine the shard folders "
          "with `microbed map --from DIR... --out DIR` or `microbed merge DIR... --out FILE.csv`\n",
          shard.k, shard.m, res.computed, res.reused, res.errors.size(), wall);
    return res.errors.empty() ? 0 : 1;
  }
  const MapOutcome mo =
      write_map_folder(dir, plan.grid, params_to_json(plan.base), res.records, command, plotters.heatmap,
                       {{"quick", plan.quick},
                        {"points", res.records.size()},
                        {"total_points", plan.points.size()},
                        {"computed", res.computed},
                        {"reused", res.reused},
                        {"wall_s", wall},
                        {"jobs", a.jobs_in_force()},
                        {"errors", res.errors}});
  if (!a.quiet) {
    std::fprintf(stderr, "map: %zu computed, %zu reused, %zu failed in %.1f s -> %zu rows, %zu PNGs in %s\n",
                 res.computed, res.reused, res.errors.size(), wall, mo.rows, mo.pngs.size(), a.out.c_str());
    if (!plotters.heatmap)
      std::fprintf(
          stderr,
          "map: PNG heat maps NOT produced (this executable has no renderer hook); data in %s/map.csv\n",
          a.out.c_str());
  }
  for (const auto& f : mo.png_failures) std::fprintf(stderr, "microbed map: PNG failed: %s\n", f.c_str());
  return res.errors.empty() && mo.png_failures.empty() ? 0 : 1;
}

}  // namespace

int map_main(int argc, char** argv, const Plotters& plotters) {
  CLI::App app{"The (Γ, g) phase map: λ, Z̄, τ_D f and the regime over the plane, per law and N.",
               "microbed map"};
  MapCmdArgs a;
  add_map_cmd_options(app, a);
  if (auto rc = cli::parse(app, argc, argv, "map")) return *rc;
  return cli::guarded_main("map", [&]() -> int {
    const std::string command = "microbed " + join_args(argc, argv);
    if (a.jobs < 0) throw cli::UsageError(fmt::format("--jobs {}: must be >= 0 (0 = all cores)", a.jobs));
    if (!a.from.empty()) return map_from(a, command, plotters);
    if (a.slurm.allow_partial && !a.slurm.active())
      throw cli::UsageError("--allow-partial goes with --from or with --slurm-script/--slurm-submit");
    check_slurm_args(a.slurm);
    const MapPlan plan = plan_map(a.grid);
    if (a.slurm.active()) {
      if (app.count("--shard"))
        throw cli::UsageError(
            "--shard does not go with --slurm-script/--slurm-submit (the array makes the shards)");
      return slurm_main(map_slurm_job(app, a.slurm, a.out, a.jobs, plan.points.size()), a.slurm);
    }
    return map_run(a, plan, command, plotters);
  });
}

}  // namespace microbed::study
