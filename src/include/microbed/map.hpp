#pragma once
// The (Γ, g) phase map: `microbed map` (docs/STUDY.md, "microbed map"). Built on the sweep machinery
// (sweep.hpp): every (law, N, Γ, g, seed) is a sweep point, so a map is resumable, runs on --jobs
// threads and shards with --shard K/M; shard folders merge (`microbed merge`, `microbed map --from`).
//
// Files of a map folder (--out DIR):
//   DIR/map.json                   the plan: grid, fixed parameters, total points, shard, this shard's points
//   DIR/points/p<index>-<hash>.json  one record per finished point (written atomically by run_sweep)
//   DIR/map.csv                    one row per (law, N, Γ, g), seeds combined (kMapColumns); unsharded only
//   DIR/*.png, DIR/manifest.json   heat maps and the command line + grid; unsharded only
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "microbed/options.hpp"
#include "microbed/params.hpp"
#include "microbed/sweep.hpp"

namespace microbed::study {

// ---------------------------------------------------------------------------------------------
// The plan: options -> grid -> points. One function builds the points and the per-point / per-shard
// commands, so that every front end (the command itself, figures, a batch-script generator) agrees.
struct MapArgs {
  cli::RunArgs run;                        // the fixed run options (grid quantities refused, see plan_map)
  std::string gammas, g_scales, laws, ns;  // lists as in sweep (used when given)
  bool gammas_given = false, g_scales_given = false, laws_given = false, ns_given = false;
  int seeds = 4;  // seeds 1..seeds
  bool seeds_given = false;
  bool quick = false;
};
// The grids of the default map and of --quick (lists as in sweep).
inline constexpr const char* kDefaultGammas = "log:1.5:50:16";
inline constexpr const char* kDefaultGScales = "log:1e-4:1:9";
inline constexpr const char* kQuickGammas = "2,5,10,30";
inline constexpr const char* kQuickGScales = "1e-4,1e-2,1";

struct MapGrid {
  std::vector<std::string> laws;  // law names, grid order
  std::vector<int> ns;
  std::vector<double> gammas, g_scales;  // strictly increasing
  std::vector<std::uint64_t> seeds;      // 1..K
  nlohmann::json to_json() const;
  static MapGrid from_json(const nlohmann::json& j);
};

struct MapPlan {
  MapGrid grid;
  Params base;                          // fixed parameters (grid quantities at their defaults)
  std::vector<SweepPoint> points;       // the whole grid: law, n, gamma, g-scale, seed (seed fastest)
  std::vector<std::string> fixed_args;  // the fixed run options as given, e.g. {"--cycles", "500"}
  std::vector<std::string> grid_args;   // map options that rebuild this grid: {"--gammas", "...", ...}
  bool quick = false;
  std::string base_hash() const { return point_hash(base, kTag); }
  // `microbed run` arguments (without the binary) that compute one point of the map on their own.
  std::vector<std::string> point_command(const SweepPoint& p) const;
  // `microbed map` arguments (without the binary) that run shard s of this map into `dir` on `jobs`
  // threads (0 = all cores).
  std::vector<std::string> shard_command(const Shard& s, const std::string& dir, int jobs) const;
  static constexpr const char* kTag = "map-v1";  // runner tag (part of every point's hash)
};
// Validates every option (one UsageError naming the bad value and what is allowed) and expands the grid.
// Defaults: Γ = log:1.5:50:16, g/g0 = log:1e-4:1:9, the constant and the VDRC law, N = 10, seeds 1..4, paper
// protocol.
// --quick: Γ = 2,5,10,30, g/g0 = 1e-4,1e-2,1, seeds 1..2, --cycles 500 --warmup 3000 (unless given).
MapPlan plan_map(const MapArgs& a);

// The map runner: run_point without the PDFs (a map needs only the scalars).
nlohmann::json map_point(const SweepPoint& pt, const RunOptions& opt);

// ---------------------------------------------------------------------------------------------
// The table.
inline constexpr const char* kMapColumns[] = {"law",
                                              "n",
                                              "gamma",
                                              "g_scale",
                                              "lambda",
                                              "lambda_err",
                                              "zbar",
                                              "zbar_err",
                                              "tau_d_f",
                                              "tau_d_f_err",
                                              "tc_elastic_fraction",
                                              "contact_time_fraction",
                                              "guard_dissipation_fraction",
                                              "regime",
                                              "seeds"};

struct MapRow {
  std::string law;
  int n = 0;
  double gamma = 0, g_scale = 0;
  double lambda = NAN, lambda_err = NAN, zbar = NAN, zbar_err = NAN, tau_d_f = NAN, tau_d_f_err = NAN;
  double tc_elastic_fraction = NAN, contact_time_fraction = NAN, guard_dissipation_fraction = NAN;
  std::string regime;
  int seeds = 0;
};

// The regime of a point (docs/STUDY.md, "Regimes"), from seed means. In order:
//   guard-set  tc_elastic_fraction > 0.2, or guard_dissipation_fraction > 0.5 (NaN: not known, ignored)
//   locked     contact_time_fraction > 0.5, or λ < 0.05 (the column rides the plate / moves as one body)
//   condensed  λ < 1 (the column's expansion is less than A0Γ: a dense cluster under a thin gas)
//   fluidised  otherwise
struct RegimeInput {
  double lambda = NAN, tc_elastic_fraction = 0, contact_time_fraction = 0, guard_dissipation_fraction = NAN;
};
inline constexpr double kGuardCollisionShare = 0.2, kGuardDissipationShare = 0.5, kLockedContactShare = 0.5,
                        kLockedLambda = 0.05, kCondensedLambda = 1.0;
std::string classify_regime(const RegimeInput& in);
inline const std::vector<std::string>& regime_names() {
  static const std::vector<std::string> v{"fluidised", "condensed", "locked", "guard-set"};
  return v;
}

// One row per (law, N, Γ, g) cell of the grid that has at least one finished seed, in grid order;
// errors are standard errors over the seeds (with one seed: the run's own batch-means error). A record
// belongs to a cell by its grid coordinates ("law", "n", "gamma", "g-scale"); records without a result or
// outside the grid are ignored.
std::vector<MapRow> map_rows(const MapGrid& g, const std::vector<PointRecord>& records);
// The same from records as run_sweep and read_point_records give them (PointRecord::from_json of each).
std::vector<MapRow> map_rows(const MapGrid& g, const std::vector<nlohmann::json>& records);
std::string map_csv(const std::vector<MapRow>& rows);

// ---------------------------------------------------------------------------------------------
// Heat maps. The core does not depend on the renderer: the map writes a description, and PNGs through
// the heat-map plotter the executable passes in (Plotters below; app/include/microbed/app/plotters.hpp).
struct HeatmapPanel {
  std::string title;
  std::vector<double> z;               // z[j * x.size() + i] (row j = y[j]); NaN = no data
  std::vector<unsigned char> flagged;  // same layout (or empty); 1 = hatched (e.g. error > 5 %)
};
struct HeatmapDesc {
  std::string title, xlabel, ylabel, zlabel;  // zlabel: the colour bar's title, with units
  std::vector<double> x, y;                   // cell centres (increasing)
  bool logx = true, logy = true;
  std::vector<HeatmapPanel> panels;  // side by side, one colour scale
  std::string flag_label;            // legend text of the hatching
  enum class Scale { Sequential, Diverging, Categorical } scale = Scale::Sequential;
  bool log_z = false;                       // sequential on a log colour scale
  double centre = 1;                        // diverging: the value at the map's centre (log scale)
  std::vector<double> contours;             // contour levels (marching squares)
  std::vector<std::string> categories;      // categorical: z holds indices into this
  std::map<std::string, std::string> text;  // PNG text chunks
};
using HeatmapHook = std::function<void(const HeatmapDesc&, const std::string& png_path)>;
// How `figures` and `map` write PNGs: given by the executable (app/include/microbed/app/plotters.hpp, with
// the renderer), empty without one (then only the CSVs and the plot descriptions are written). The core never
// draws itself.
struct Plotters {
  PlotHook plot;
  HeatmapHook heatmap;
};

// ---------------------------------------------------------------------------------------------
// Output.
struct MapOutcome {
  std::vector<std::string> pngs, png_failures;
  std::size_t rows = 0;
};
// Writes DIR/map.csv, the PNGs (through `heatmap`, when set) and DIR/manifest.json (`command`, the grid,
// the rows' summary, the PNGs). `extra` is merged into the manifest.
MapOutcome write_map_folder(const std::filesystem::path& dir, const MapGrid& grid,
                            const nlohmann::json& base_params, const std::vector<nlohmann::json>& records,
                            const std::string& command, const HeatmapHook& heatmap,
                            const nlohmann::json& extra = nlohmann::json::object());

// True when DIR holds a map.json (a map folder or shard folder).
bool is_map_folder(const std::filesystem::path& dir);
// Collects the records of map (shard) folders: checks they are parts of one map (same grid and fixed
// parameters; UsageError naming the folder otherwise), lists missing points on stderr (an error unless
// allow_partial). Returns the plan's grid, base parameters and the records by index.
struct CollectedMap {
  MapGrid grid;
  nlohmann::json base_params;
  nlohmann::json plan;                  // map.json of the first folder
  std::vector<nlohmann::json> records;  // by index
  std::size_t total = 0, missing = 0;
};
CollectedMap collect_map_folders(const std::vector<std::string>& dirs, const char* command);

// `microbed figures`' fig9_map/: the default map (--quick: the quick map) run through the figures' cache
// folder `cache` (points named by hash), written to `dir` like a map folder. `results` gets the map's
// key numbers (regime counts and map_claims) for summary.json.
SweepOutcome run_map_figure(const std::filesystem::path& dir, const std::filesystem::path& cache, bool quick,
                            int jobs, bool quiet, const HeatmapHook& heatmap, nlohmann::json& results);

}  // namespace microbed::study
