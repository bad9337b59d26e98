#pragma once
// Parameter sweeps: grids of run points, run in parallel, resumable, shardable, mergeable; and the
// plot hook of `microbed figures`. See docs/STUDY.md for the commands built on this.
//
// Files of a sweep folder (--out DIR):
//   DIR/sweep.json            what the sweep is: grid axes, total points, shard, fixed parameters
//   DIR/points/p<index>-<hash>.json   one file per finished point, written atomically (temp + rename)
//   DIR/results.csv, results.jsonl    the table of this folder's points (rewritten at the end)
//   DIR/point-<index>/        per-point outputs with --point-dirs (result.json, r_pdf.csv, v_pdf.csv)
// A point file exists only once its point is finished, so a killed sweep loses only the points that
// were running; a restart finds the finished ones by name and recomputes the rest. <hash> is a hash
// of every parameter of the point (and the runner's tag), so changing a fixed option never reuses a
// stale result.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "microbed/params.hpp"
#include "microbed/record.hpp"
#include "microbed/run.hpp"

namespace microbed::study {

// ---------------------------------------------------------------------------------------------
// Grids
// A list of numbers: comma-separated items, each a number, a linear range `start:stop:count`
// (count >= 1 values, both ends included) or a log range `log:start:stop:count` (geometric, both
// ends included, start, stop > 0); interior values of a range are rounded to 6 significant
// digits so that labels stay readable. Example: "0.5,log:1:100:5" = 0.5 1 3.16228 10 31.6228 100.
// Throws cli::UsageError naming the item.
std::vector<double> parse_number_list(const std::string& spec);
// Values of one grid axis as option texts, read by the option's kind (cli::RunOption::kind): numbers and
// integers accept number lists; words a comma list (--law also "all").
std::vector<std::string> parse_axis_values(const std::string& name, const std::string& spec);
// Shortest text that reads back as the same double (for option texts and keys).
std::string format_number(double x);
// A table cell: format_number of a finite x, empty for NaN and infinities.
std::string csv_number(double x);
// The items of s between the separators (none for an empty s; a trailing separator ends an empty item).
std::vector<std::string> split(const std::string& s, char sep);

struct GridAxis {
  std::string name;                 // run option name without dashes, e.g. "g-scale"
  std::vector<std::string> values;  // option texts
};
struct SweepPoint {
  std::size_t index = 0;                                    // position in the full grid (last axis fastest)
  std::vector<std::pair<std::string, std::string>> coords;  // (option, value) of each axis
  Params params;
  std::string tag;            // runner flavour, part of the hash (e.g. "spectrum")
  std::string hash;           // 16 hex digits, see point_hash
  std::string label() const;  // "gamma=5 g-scale=1e-4"
};
// Every combination of the axes applied (cli::apply_option) over `base`, each validated. Throws
// cli::UsageError listing every invalid point's problems.
std::vector<SweepPoint> expand_grid(const Params& base, const std::vector<GridAxis>& axes);
// FNV-1a of params_to_json(p) and tag, as 16 hex digits.
std::string point_hash(const Params& p, const std::string& tag = {});

struct Shard {
  int k = 1, m = 1;  // the k-th (1-based) of m parts
};
// "K/M" with 1 <= K <= M; throws cli::UsageError.
Shard parse_shard(const std::string& s);
// Points are dealt round-robin (index % m == k − 1): shards are disjoint, cover the grid, and each
// gets a similar mix of cheap and expensive points.
// Prints "microbed CMD: n of total points missing: i j k ..." on stderr and, when the folders' shard
// labels ("K/M") are one M-way split, which shards hold them (a shard, or Slurm array task, to rerun).
void report_missing_points(const char* command, const std::vector<std::size_t>& missing, std::size_t total,
                           const std::set<std::string>& shard_labels);
inline bool in_shard(std::size_t index, const Shard& s) {
  return static_cast<int>(index % static_cast<std::size_t>(s.m)) == s.k - 1;
}

// ---------------------------------------------------------------------------------------------
// Running
// A point's record: {"index", "hash", "label", "grid": {opt: text}, "result": RunResult::to_json(),
// "pdf": {"r", "r_pair", "r_plate", "v"}, ...runner extras}. pdf entries are HistView::to_json()
// (record.hpp): only the bins of the non-empty range stored. This JSON is the disk format (the cache);
// study code reads it through PointRecord (record.hpp).
using PointRunner = std::function<nlohmann::json(const SweepPoint&, const RunOptions&)>;
// The same PDF over a range doubled `doublings` times about its centre, bins merged in pairs (as a growing
// Histogram does); needs bins divisible by 4. Puts PDFs of one quantity whose automatic ranges grew by
// different amounts (velocity PDFs of different seeds) on one grid.
HistView widen(const HistView& v, int doublings);
// How many doublings take v's range to `to`'s (same bin count and centre, width ratio a power of 2), or -1.
int doublings_between(const HistView& v, const HistView& to);
// run_protocol + the record above.
nlohmann::json run_point(const SweepPoint& pt, const RunOptions& opt);
// The record of an already computed result (used by run_point and by runners that post-process).
nlohmann::json point_record(const SweepPoint& pt, const RunResult& r);

struct SweepOptions {
  int jobs = 0;                 // worker threads; 0 = all cores
  std::filesystem::path out;    // sweep folder; empty = keep nothing on disk
  bool point_dirs = false;      // also DIR/point-<index>/ with result.json and PDFs
  bool index_in_name = true;    // file name p<index>-<hash>.json (false: <hash>.json, a cache)
  bool quiet = false;           // no progress output
  std::string label = "sweep";  // progress prefix
  PointRunner runner;           // empty = run_point
};
struct SweepOutcome {
  std::vector<nlohmann::json> records;  // finished points (reused + computed), by index
  std::size_t computed = 0, reused = 0;
  std::vector<std::string> errors;  // one per failed point ("point 3 (gamma=5): ...")
  bool interrupted = false;         // stopped by SIGINT/SIGTERM
  double wall_s = 0;
  std::uint64_t collisions = 0;  // collisions computed in this call (warm-up included)
};
// Run the points (skipping those already finished in opt.out) on opt.jobs threads. Progress on
// stderr: a bar when stderr is a terminal, a plain line per finished point otherwise. On SIGINT or
// SIGTERM no new point starts, running points are abandoned, and `interrupted` is set.
SweepOutcome run_sweep(const std::vector<SweepPoint>& points, const SweepOptions& opt);

// ---------------------------------------------------------------------------------------------
// Tables
// One flat row of a record: index, hash, then every scalar of "result" with nested objects joined
// by '.', e.g. "params.gamma"; arrays are written as JSON text.
nlohmann::json flat_row(const nlohmann::json& record);
// CSV with a header: columns "index","hash" first, then the union of the rows' keys, sorted.
std::string rows_to_csv(const std::vector<nlohmann::json>& flat_rows);
std::string rows_to_jsonl(const std::vector<nlohmann::json>& flat_rows);
// Every point record found in DIR/points (any names), sorted by index.
std::vector<nlohmann::json> read_point_records(const std::filesystem::path& dir);

// ---------------------------------------------------------------------------------------------
// Plots of `microbed figures`. The core must not depend on the renderer, so the figures command
// writes CSV + manifest + a plot description (plots.json) always, and PNGs through the plotter the
// executable passes in (map.hpp's Plotters; app/include/microbed/app/plotters.hpp with the renderer).
struct PlotSeries {
  std::string name;
  std::vector<double> x, y, yerr;
  std::string style = "linemarkers";  // "line", "markers", "linemarkers", "steps"
};
struct PlotDesc {
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;
  std::vector<PlotSeries> series;
  std::map<std::string, std::string> text;  // metadata (version, parameters)
};
using PlotHook = std::function<void(const PlotDesc&, const std::string& png_path)>;  // see map.hpp's Plotters
nlohmann::json plot_to_json(const PlotDesc& p);

}  // namespace microbed::study
