// `microbed sweep` and `microbed merge`. See docs/STUDY.md.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <thread>

#include "microbed/app/cli.hpp"
#include "microbed/app/commands.hpp"
#include "microbed/app/slurm.hpp"
#include "microbed/io.hpp"
#include "microbed/law_table.hpp"
#include "microbed/map.hpp"
#include "microbed/sweep.hpp"

namespace microbed::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Run options that may be grid axes, in grid order (the last varies fastest): the option table's axis ranks.
std::vector<const cli::RunOption*> axis_options() {
  std::vector<const cli::RunOption*> v;
  for (const cli::RunOption& o : cli::run_options())
    if (o.axis_rank >= 0) v.push_back(&o);
  std::sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->axis_rank < b->axis_rank; });
  return v;
}

const char* kSweepFooter = R"(
Grid options: --gamma, --g-scale, --law, --n, --r, --seed take a LIST (and so does any other numeric
run option, e.g. --tc 1e-6,1e-5,1e-4). A list is comma-separated items, each one of
  a number                 5
  start:stop:count         1:10:4        -> 1 4 7 10 (linear, both ends included)
  log:start:stop:count     log:1:100:5   -> 1 3.16 10 31.6 100 (geometric)
and --law takes law names (or "all" = {}). The grid is every combination,
ordered law, n, g-scale, r, ..., gamma, seed (seed fastest). Every other run option is fixed. With no
LIST the grid is one point (one row), e.g. to write one run's row in the table's columns.

Output: with --out DIR, one file per finished point in DIR/points (atomic), DIR/sweep.json and, at the
end, DIR/results.csv and DIR/results.jsonl (one row per point, every observable of `run --json`).
Rerunning the same command resumes: finished points are kept, unfinished ones recomputed. Without --out
the CSV table goes to stdout. --shard K/M runs the K-th of M round-robin parts (index % M == K-1);
`microbed merge DIR... --out FILE` joins the parts into the table of the unsharded sweep.
--slurm-script FILE (--slurm-submit) writes (and submits) a Slurm job array of M shards (--slurm-tasks M)
and its merge step instead of running here; see docs/STUDY.md.
Exit status: 0 all points done, 1 some point failed, 2 usage error, 130 interrupted (resumable).)";

std::string join_args(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
  return s;
}

}  // namespace

namespace {

// The options of `microbed sweep` besides the run options.
struct SweepArgs {
  std::string out, shard_text = "1/1", csv_file, jsonl_file;
  int jobs = 0;
  bool point_dirs = false, quiet = false, dry_run = false;
  SlurmArgs slurm;
};

void add_sweep_options(CLI::App& app, SweepArgs& a) {
  app.add_option("--out", a.out, "sweep folder: per-point files, results.csv/.jsonl; resumes when it exists")
      ->type_name("DIR")
      ->check(cli::non_empty("a folder name"));
  add_shard_options(app, a.jobs, a.shard_text);
  app.add_flag("--point-dirs", a.point_dirs,
               "also write DIR/point-<index>/ (result.json, r_pdf.csv, v_pdf.csv)");
  app.add_option("--csv", a.csv_file, "also write the table as CSV to FILE")
      ->type_name("FILE")
      ->check(cli::non_empty("a file name"));
  app.add_option("--jsonl", a.jsonl_file, "also write the table as JSON lines to FILE")
      ->type_name("FILE")
      ->check(cli::non_empty("a file name"));
  app.add_flag("--quiet,-q", a.quiet, "no progress on stderr");
  app.add_flag("--dry-run", a.dry_run, "list the points of this shard (index, hash, label) and stop");
  add_slurm_options(app, a.slurm);
}

// Grid axes out of the run options (taken out of `given`); the rest stay fixed.
std::vector<GridAxis> grid_axes(cli::RunArgs& args) {
  std::vector<GridAxis> axes;
  for (const cli::RunOption* o : axis_options()) {
    const std::string name(o->name);
    auto it = args.given.find(name);
    if (it == args.given.end()) continue;
    const std::string v = it->second;
    if (o->always_axis || v.find_first_of(",:") != std::string::npos) {
      axes.push_back(GridAxis{name, parse_axis_values(name, v)});
      args.given.erase(it);
    }
  }
  return axes;
}

// Every output is checked before anything is made or run: a bad one must not cost the sweep. A table
// file inside the --out folder is checked once that folder exists.
void check_outputs(const SweepArgs& a) {
  auto in_out = [&](const std::string& f) {
    return !a.out.empty() &&
           (fs::path(f).parent_path() / "").lexically_normal() == (fs::path(a.out) / "").lexically_normal();
  };
  if (!a.csv_file.empty() && !in_out(a.csv_file)) cli::usable_out_file("--csv", a.csv_file);
  if (!a.jsonl_file.empty() && !in_out(a.jsonl_file)) cli::usable_out_file("--jsonl", a.jsonl_file);
  if (!a.out.empty()) cli::usable_out_dir("--out", a.out);
  if (!a.csv_file.empty() && in_out(a.csv_file)) cli::usable_out_file("--csv", a.csv_file);
  if (!a.jsonl_file.empty() && in_out(a.jsonl_file)) cli::usable_out_file("--jsonl", a.jsonl_file);
}

// DIR/sweep.json: what the sweep is (its grid, shard and points), with a note when DIR held another.
void write_sweep_manifest(const SweepArgs& a, const std::string& command, const std::vector<GridAxis>& axes,
                          const Params& base, std::size_t total, const Shard& shard,
                          const std::vector<SweepPoint>& mine) {
  json m;
  m["command"] = command;
  m["version"] = MICROBED_VERSION;
  m["axes"] = json::array();
  for (const auto& ax : axes) m["axes"].push_back({{"name", ax.name}, {"values", ax.values}});
  m["total_points"] = total;
  m["shard"] = fmt::format("{}/{}", shard.k, shard.m);
  m["base_params"] = params_to_json(base);
  m["base_hash"] = point_hash(base);
  m["points"] = json::array();
  for (const auto& p : mine)
    m["points"].push_back({{"index", p.index}, {"hash", p.hash}, {"label", p.label()}});
  const fs::path mf = fs::path(a.out) / "sweep.json";
  if (fs::exists(mf)) {
    const json old = json::parse(io::read_file(mf));
    if (old.value("base_hash", "") != m["base_hash"] || old.value("axes", json()) != m["axes"] ||
        old.value("shard", "") != m["shard"])
      std::fprintf(
          stderr,
          "microbed sweep: note: %s held a different sweep (grid, shard or fixed options); its finished "
          "points are reused only where every parameter matches\n",
          a.out.c_str());
  }
  io::write_atomic(mf, m.dump(2) + "\n");
}

// The table of the finished points: results.csv/.jsonl in --out, --csv, --jsonl, or stdout.
void write_tables(const SweepArgs& a, const SweepOutcome& res) {
  std::vector<json> rows;
  for (const auto& r : res.records) rows.push_back(flat_row(r));
  const std::string csv = rows_to_csv(rows), jsonl = rows_to_jsonl(rows);
  if (!a.out.empty()) {
    io::write_atomic(fs::path(a.out) / "results.csv", csv);
    io::write_atomic(fs::path(a.out) / "results.jsonl", jsonl);
  }
  if (!a.csv_file.empty()) io::write_atomic(a.csv_file, csv);
  if (!a.jsonl_file.empty()) io::write_atomic(a.jsonl_file, jsonl);
  if (a.out.empty() && a.csv_file.empty() && a.jsonl_file.empty()) std::fputs(csv.c_str(), stdout);
}

// Runs this shard's points (or lists them, or hands them to Slurm); the exit status.
int sweep_body(const CLI::App& app, SweepArgs& a, cli::RunArgs& args, const std::string& command) {
  const std::vector<GridAxis> axes = grid_axes(args);
  // A random-law axis needs its PDF loaded per point; the base must be valid on its own.
  const Params base = cli::resolve(args);
  const Shard shard = parse_shard(a.shard_text);
  if (a.point_dirs && a.out.empty()) throw cli::UsageError("--point-dirs needs --out DIR");
  if (a.jobs < 0) throw cli::UsageError(fmt::format("--jobs {}: must be >= 0 (0 = all cores)", a.jobs));
  const auto all = expand_grid(base, axes);
  check_slurm_args(a.slurm);
  if (a.slurm.active()) {  // a Slurm job array of shards instead of running here
    if (app.count("--shard") || a.dry_run || !a.csv_file.empty() || !a.jsonl_file.empty())
      throw cli::UsageError(
          "--shard, --dry-run, --csv and --jsonl do not go with --slurm-script/--slurm-submit (the "
          "array makes the shards; its merge step writes --out's results.csv and results.jsonl)");
    return slurm_main(sweep_slurm_job(app, a.slurm, a.out, a.jobs, all.size()), a.slurm);
  }
  std::vector<SweepPoint> mine;
  for (const auto& p : all)
    if (in_shard(p.index, shard)) mine.push_back(p);
  if (a.dry_run) {
    for (const auto& p : mine) std::printf("%zu %s %s\n", p.index, p.hash.c_str(), p.label().c_str());
    return 0;
  }
  check_outputs(a);
  if (!a.out.empty()) write_sweep_manifest(a, command, axes, base, all.size(), shard, mine);
  if (!a.quiet && axes.empty())
    std::fprintf(
        stderr,
        "sweep: no grid axis given, so one point (a grid is a LIST of values, e.g. --gamma 2,5,10 or "
        "--g-scale log:1e-4:1:5; see microbed sweep --help)\n");
  if (!a.quiet)
    std::fprintf(stderr, "sweep: %zu points in the grid, %zu in shard %d/%d, %d jobs%s\n", all.size(),
                 mine.size(), shard.k, shard.m,
                 a.jobs > 0 ? a.jobs : static_cast<int>(std::thread::hardware_concurrency()),
                 a.out.empty() ? " (no --out: not resumable)" : "");
  SweepOptions so;
  so.jobs = a.jobs;
  so.out = a.out;
  so.point_dirs = a.point_dirs;
  so.quiet = a.quiet;
  const SweepOutcome res = run_sweep(mine, so);
  write_tables(a, res);
  if (!a.quiet)
    std::fprintf(stderr, "sweep: %zu computed, %zu reused, %zu failed in %.1f s%s%s\n", res.computed,
                 res.reused, res.errors.size(), res.wall_s, a.out.empty() ? "" : "; table in ",
                 a.out.empty() ? "" : (fs::path(a.out) / "results.csv").c_str());
  if (res.interrupted) {
    std::fprintf(stderr, "microbed sweep: interrupted; %zu of %zu points are finished%s\n",
                 res.records.size(), mine.size(), a.out.empty() ? "" : "; rerun the same command to resume");
    return 130;
  }
  for (const auto& e : res.errors) std::fprintf(stderr, "microbed sweep: %s\n", e.c_str());
  return res.errors.empty() ? 0 : 1;
}

}  // namespace

int sweep_main(int argc, char** argv) {
  CLI::App app{"A grid of run points in parallel; resumable (--out DIR) and shardable (--shard K/M).",
               "microbed sweep"};
  cli::RunArgs args;
  cli::add_run_options(app, args);
  SweepArgs a;
  add_sweep_options(app, a);
  app.footer(fmt::format(fmt::runtime(kSweepFooter), law_names(",", LawSet::NoFile)));
  if (auto rc = cli::parse(app, argc, argv, "sweep")) return *rc;
  return cli::guarded_main(
      "sweep", [&]() -> int { return sweep_body(app, a, args, "microbed " + join_args(argc, argv)); });
}

int merge_main(int argc, char** argv) {
  CLI::App app{"Combine the folders of a sharded sweep into the table of the unsharded sweep.",
               "microbed merge"};
  std::vector<std::string> dirs;
  std::string out, format;
  bool allow_partial = false;
  app.add_option("dirs", dirs, "sweep folders (--out of each shard)")->required()->type_name("DIR...");
  app.add_option("--out,-o", out, "the merged table")
      ->required()
      ->type_name("FILE")
      ->check(cli::non_empty("a file name"));
  app.add_option("--format", format, "csv or jsonl (default: from the extension of --out, else csv)")
      ->check(CLI::IsMember({"csv", "jsonl"}));
  app.add_flag("--allow-partial", allow_partial, "write the table even when points of the grid are missing");
  if (auto rc = cli::parse(app, argc, argv, "merge")) return *rc;
  if (is_map_folder(dirs.front())) return merge_map_main(dirs, out, allow_partial);  // map shard folders
  return cli::guarded_main("merge", [&]() -> int {
    cli::usable_out_file("--out", out);  // before reading the folders, not after
    if (format.empty()) format = fs::path(out).extension() == ".jsonl" ? "jsonl" : "csv";
    json ref;
    std::map<std::size_t, json> by_index;
    std::set<std::string> shards;
    for (const auto& d : dirs) {
      const fs::path mf = fs::path(d) / "sweep.json";
      if (!fs::is_regular_file(mf))
        throw cli::UsageError(fmt::format("{}: no sweep.json (not a sweep folder)", d));
      const json m = json::parse(io::read_file(mf));
      if (ref.is_null())
        ref = m;
      else if (m["axes"] != ref["axes"] || m["base_hash"] != ref["base_hash"] ||
               m["total_points"] != ref["total_points"])
        throw cli::UsageError(
            fmt::format("{}: a different sweep than {} (grid or fixed options differ)", d, dirs[0]));
      if (!shards.insert(m.value("shard", "")).second)
        std::fprintf(stderr, "microbed merge: note: shard %s given twice\n", m.value("shard", "").c_str());
      std::map<std::string, json> recs;
      for (auto& r : read_point_records(d))
        recs[r.value("hash", "") + "#" + std::to_string(r.value("index", 0ul))] = r;
      for (const auto& p : m["points"]) {
        const std::size_t idx = p["index"];
        const std::string h = p["hash"];
        auto it = recs.find(h + "#" + std::to_string(idx));
        if (it == recs.end()) continue;  // not finished in that folder
        auto [pos, fresh] = by_index.emplace(idx, it->second);
        if (!fresh && pos->second.value("hash", "") != h)
          throw cli::UsageError(fmt::format("point {} has different parameters in two folders", idx));
      }
    }
    const std::size_t total = ref["total_points"];
    std::vector<std::size_t> missing;
    for (std::size_t i = 0; i < total; ++i)
      if (!by_index.count(i)) missing.push_back(i);
    if (!missing.empty()) {
      report_missing_points("merge", missing, total, shards);
      if (!allow_partial) return 1;
    }
    std::vector<json> rows;
    for (const auto& [i, r] : by_index) rows.push_back(flat_row(r));
    io::write_atomic(out, format == "csv" ? rows_to_csv(rows) : rows_to_jsonl(rows));
    std::fprintf(stderr, "merge: %zu points from %zu folders -> %s\n", rows.size(), dirs.size(), out.c_str());
    return 0;
  });
}

}  // namespace microbed::study
