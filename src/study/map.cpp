// `microbed map`: the (Γ, g) phase map on the sweep machinery. See map.hpp and docs/STUDY.md.
#include "microbed/map.hpp"
#include "microbed/slurm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "microbed/analysis.hpp"
#include "microbed/io.hpp"

namespace microbed::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* kDefaultGammas = "log:1.5:50:16";
const char* kDefaultGScales = "log:1e-4:1:9";
const char* kQuickGammas = "2,5,10,30";
const char* kQuickGScales = "1e-4,1e-2,1";

std::string join(const std::vector<std::string>& v, const char* sep = ",") {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::stringstream ss(s);
  while (std::getline(ss, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

// A number list of a grid option, strictly increasing, each value checked by `ok` (which returns the
// problem or "").
std::vector<double> grid_list(const char* opt, const std::string& spec,
                              const std::function<std::string(double)>& ok) {
  std::vector<double> v;
  try {
    v = parse_number_list(spec);
  } catch (const cli::UsageError& e) {
    throw cli::UsageError(fmt::format("{} '{}': {}", opt, spec, e.what()));
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string why = ok(v[i]);
    if (!why.empty()) throw cli::UsageError(fmt::format("{} '{}': {} (got {})", opt, spec, why, format_number(v[i])));
    if (i > 0 && !(v[i] > v[i - 1]))
      throw cli::UsageError(fmt::format("{} '{}': values must be strictly increasing ({} after {})", opt, spec,
                                        format_number(v[i]), format_number(v[i - 1])));
  }
  return v;
}

double jnum(const json& j, const char* k) {
  if (!j.is_object() || !j.contains(k) || !j[k].is_number()) return NAN;
  return j[k].get<double>();
}

struct Stat {
  double mean = NAN, err = NAN;
  int n = 0;
};
// Mean and standard error over seeds of result[key]; with one seed, the run's own key_err.
Stat over(const std::vector<const json*>& recs, const char* key, bool with_err) {
  std::vector<double> v;
  double single_err = NAN;
  for (const json* r : recs) {
    const json& res = (*r)["result"];
    const double x = jnum(res, key);
    if (std::isfinite(x)) {
      v.push_back(x);
      if (with_err) single_err = jnum(res, (std::string(key) + "_err").c_str());
    }
  }
  Stat s;
  if (v.empty()) return s;
  const auto m = analysis::mean_err(v);
  s.mean = m.mean;
  s.n = m.n;
  s.err = m.n >= 2 ? m.err : single_err;
  return s;
}

std::string cell(double x) { return std::isfinite(x) ? format_number(x) : ""; }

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
    app.add_option_function<std::string>(
           name,
           [&value, &given](const std::string& v) {
             value = v;
             given = true;
           },
           help)
        ->type_name("LIST");
  };
  list_opt("--gammas", a.gammas, a.gammas_given,
           fmt::format("Γ grid, a list as in sweep (default {} = 16 values 1.5 ... 50)", kDefaultGammas));
  list_opt("--g-scales", a.g_scales, a.g_scales_given,
           fmt::format("g/g0 grid, each in (0, 1e3] (default {} = 9 values 1e-4 ... 1)", kDefaultGScales));
  list_opt("--laws", a.laws, a.laws_given,
           "restitution laws, comma-separated: crc, vdrc, bizon, mcnamara-falcon (default crc,vdrc)");
  list_opt("--ns", a.ns, a.ns_given, "numbers of rods N, a list (default 10; 10,30 adds fig 7's N = 30)");
  app.add_option_function<std::string>(
         "--seeds",
         [&a](const std::string& s) {
           a.seeds_given = true;
           char* end = nullptr;
           const long k = std::strtol(s.c_str(), &end, 10);
           if (s.empty() || *end != '\0' || k < 1 || k > 1000)
             throw CLI::ValidationError("--seeds", fmt::format("'{}': must be an integer in 1..1000 (seeds 1..K)", s));
           a.seeds = static_cast<int>(k);
         },
         "K: seeds 1..K per point (default 4)")
      ->type_name("K");
  app.add_flag("--quick", a.quick,
               fmt::format("coarse grid and short statistics for CI: Γ = {}, g/g0 = {}, seeds 1..2, --cycles 500 "
                           "--warmup 3000 (options given win)",
                           kQuickGammas, kQuickGScales));
}

json MapGrid::to_json() const {
  return {{"laws", laws}, {"ns", ns}, {"gammas", gammas}, {"g_scales", g_scales}, {"seeds", seeds}};
}
MapGrid MapGrid::from_json(const json& j) {
  MapGrid g;
  g.laws = j.at("laws").get<std::vector<std::string>>();
  g.ns = j.at("ns").get<std::vector<int>>();
  g.gammas = j.at("gammas").get<std::vector<double>>();
  g.g_scales = j.at("g_scales").get<std::vector<double>>();
  g.seeds = j.at("seeds").get<std::vector<std::uint64_t>>();
  return g;
}

MapPlan plan_map(const MapArgs& a0) {
  MapArgs a = a0;
  // The grid options replace the run options of the same quantity.
  const std::pair<const char*, const char*> replaced[] = {
      {"gamma", "--gammas"}, {"g-scale", "--g-scales"}, {"law", "--laws"}, {"n", "--ns"}, {"seed", "--seeds"}};
  for (const auto& [run_opt, grid_opt] : replaced)
    if (a.run.given.count(run_opt))
      throw cli::UsageError(fmt::format("--{} '{}': map's {} is a grid: use {} LIST instead", run_opt,
                                        a.run.given.at(run_opt), run_opt, grid_opt));
  MapPlan plan;
  plan.quick = a.quick;
  if (a.quick) {
    if (!a.gammas_given) a.gammas = kQuickGammas;
    if (!a.g_scales_given) a.g_scales = kQuickGScales;
    if (!a.seeds_given) a.seeds = 2;
    a.run.given.emplace("cycles", "500");
    a.run.given.emplace("warmup", "3000");
  } else {
    if (!a.gammas_given) a.gammas = kDefaultGammas;
    if (!a.g_scales_given) a.g_scales = kDefaultGScales;
  }
  if (!a.laws_given) a.laws = "crc,vdrc";
  if (!a.ns_given) a.ns = "10";
  if (a.laws.empty()) throw cli::UsageError("--laws '': empty list of laws; allowed: crc, vdrc, bizon, mcnamara-falcon");
  if (a.seeds < 1) throw cli::UsageError(fmt::format("--seeds {}: must be an integer in 1..1000", a.seeds));

  MapGrid& g = plan.grid;
  g.gammas = grid_list("--gammas", a.gammas, [](double x) { return x > 0 ? "" : "every Γ must be > 0"; });
  g.g_scales = grid_list("--g-scales", a.g_scales,
                         [](double x) { return x > 0 && x <= 1e3 ? "" : "every g/g0 must be in (0, 1e3]"; });
  for (double x : grid_list("--ns", a.ns, [](double x) {
         return x >= 1 && x <= 1e6 && x == std::floor(x) ? "" : "every N must be an integer in 1..1000000";
       }))
    g.ns.push_back(static_cast<int>(x));
  for (const std::string& s : split(a.laws, ',')) {
    const auto law = parse_law(s);
    if (!law || *law == Law::Random)
      throw cli::UsageError(fmt::format("--laws '{}': '{}' is not a law of the map; allowed: crc, vdrc, bizon, "
                                        "mcnamara-falcon",
                                        a.laws, s));
    if (std::find(g.laws.begin(), g.laws.end(), s) != g.laws.end())
      throw cli::UsageError(fmt::format("--laws '{}': '{}' is given twice", a.laws, s));
    g.laws.push_back(s);
  }
  for (int s = 1; s <= a.seeds; ++s) g.seeds.push_back(static_cast<std::uint64_t>(s));

  plan.base = cli::resolve(a.run);
  for (const auto& [k, v] : a.run.given) {
    plan.fixed_args.push_back("--" + k);
    plan.fixed_args.push_back(v);
  }
  if (!a.run.preset.empty()) plan.fixed_args.insert(plan.fixed_args.end(), {"--preset", a.run.preset});
  if (!a.run.config.empty()) plan.fixed_args.insert(plan.fixed_args.end(), {"--config", a.run.config});
  if (a.run.validate) plan.fixed_args.push_back("--validate");

  std::vector<std::string> gam, gs, ns;
  for (double x : g.gammas) gam.push_back(format_number(x));
  for (double x : g.g_scales) gs.push_back(format_number(x));
  for (int n : g.ns) ns.push_back(std::to_string(n));
  std::vector<std::string> seeds;
  for (auto s : g.seeds) seeds.push_back(std::to_string(s));
  plan.grid_args = {"--laws", join(g.laws), "--ns", join(ns), "--gammas", join(gam),
                    "--g-scales", join(gs), "--seeds", std::to_string(g.seeds.size())};
  // Grid order: law, n, gamma, g-scale, seed (seed fastest, so a cell's seeds are neighbours).
  const std::vector<GridAxis> axes{{"law", g.laws}, {"n", ns}, {"gamma", gam}, {"g-scale", gs}, {"seed", seeds}};
  plan.points = expand_grid(plan.base, axes);
  for (auto& p : plan.points) {
    p.tag = MapPlan::kTag;
    p.hash = point_hash(p.params, p.tag);
  }
  return plan;
}

std::vector<std::string> MapPlan::point_command(const SweepPoint& p) const {
  std::vector<std::string> c{"run"};
  for (const auto& [k, v] : p.coords) c.insert(c.end(), {"--" + k, v});
  c.insert(c.end(), fixed_args.begin(), fixed_args.end());
  return c;
}

std::vector<std::string> MapPlan::shard_command(const Shard& s, const std::string& dir, int jobs) const {
  std::vector<std::string> c{"map"};
  c.insert(c.end(), grid_args.begin(), grid_args.end());
  c.insert(c.end(), fixed_args.begin(), fixed_args.end());
  c.insert(c.end(), {"--shard", fmt::format("{}/{}", s.k, s.m), "--jobs", std::to_string(jobs), "--out", dir});
  return c;
}

json map_point(const SweepPoint& pt, const RunOptions& opt) {
  json rec = run_point(pt, opt);
  rec.erase("pdf");
  return rec;
}

// ---------------------------------------------------------------------------------------------
std::string classify_regime(const RegimeInput& in) {
  if (in.tc_elastic_fraction > kGuardCollisionShare ||
      (std::isfinite(in.guard_dissipation_fraction) && in.guard_dissipation_fraction > kGuardDissipationShare))
    return "guard-set";
  if (in.contact_time_fraction > kLockedContactShare || (std::isfinite(in.lambda) && in.lambda < kLockedLambda))
    return "locked";
  if (!std::isfinite(in.lambda) || in.lambda < kCondensedLambda) return "condensed";
  return "fluidised";
}

std::vector<MapRow> map_rows(const MapGrid& g, const std::vector<json>& records) {
  // Cell of a record from its grid coordinates (the option texts the point was made from).
  auto find_d = [](const std::vector<double>& v, const std::string& s) -> long {
    const double x = std::strtod(s.c_str(), nullptr);
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i] == x) return static_cast<long>(i);
    return -1;
  };
  const std::size_t nl = g.laws.size(), nn = g.ns.size(), ng = g.gammas.size(), nq = g.g_scales.size();
  std::vector<std::vector<const json*>> cells(nl * nn * ng * nq);
  for (const json& r : records) {
    if (!r.contains("grid") || !r.contains("result")) continue;
    const json& gr = r["grid"];
    const auto law_it = std::find(g.laws.begin(), g.laws.end(), gr.value("law", ""));
    const long il = law_it == g.laws.end() ? -1 : law_it - g.laws.begin();
    long in = -1;
    const int n = std::atoi(gr.value("n", "").c_str());
    for (std::size_t i = 0; i < nn; ++i)
      if (g.ns[i] == n) in = static_cast<long>(i);
    const long ig = find_d(g.gammas, gr.value("gamma", "")), iq = find_d(g.g_scales, gr.value("g-scale", ""));
    if (il < 0 || in < 0 || ig < 0 || iq < 0) continue;
    cells[((il * nn + in) * ng + ig) * nq + iq].push_back(&r);
  }
  std::vector<MapRow> rows;
  for (std::size_t il = 0; il < nl; ++il)
    for (std::size_t in = 0; in < nn; ++in)
      for (std::size_t ig = 0; ig < ng; ++ig)
        for (std::size_t iq = 0; iq < nq; ++iq) {
          const auto& v = cells[((il * nn + in) * ng + ig) * nq + iq];
          if (v.empty()) continue;
          MapRow row;
          row.law = g.laws[il];
          row.n = g.ns[in];
          row.gamma = g.gammas[ig];
          row.g_scale = g.g_scales[iq];
          const Stat l = over(v, "lambda", true), z = over(v, "zbar", true), t = over(v, "tau_d_f", true);
          row.lambda = l.mean, row.lambda_err = l.err;
          row.zbar = z.mean, row.zbar_err = z.err;
          row.tau_d_f = t.mean, row.tau_d_f_err = t.err;
          row.tc_elastic_fraction = over(v, "tc_elastic_fraction", false).mean;
          row.contact_time_fraction = over(v, "contact_time_fraction", false).mean;
          // Not every engine reports the guard's share of the dissipation: absent -> NaN (an empty cell).
          row.guard_dissipation_fraction = over(v, "guard_dissipation_fraction", false).mean;
          row.seeds = static_cast<int>(v.size());
          RegimeInput ri;
          ri.lambda = row.lambda;
          ri.tc_elastic_fraction = std::isfinite(row.tc_elastic_fraction) ? row.tc_elastic_fraction : 0;
          ri.contact_time_fraction = std::isfinite(row.contact_time_fraction) ? row.contact_time_fraction : 0;
          ri.guard_dissipation_fraction = row.guard_dissipation_fraction;
          row.regime = classify_regime(ri);
          rows.push_back(row);
        }
  return rows;
}

std::string map_csv(const std::vector<MapRow>& rows) {
  std::vector<std::string> head(std::begin(kMapColumns), std::end(kMapColumns));
  std::string s = join(head) + "\n";
  for (const auto& r : rows) {
    const std::vector<std::string> c{r.law,
                                     std::to_string(r.n),
                                     cell(r.gamma),
                                     cell(r.g_scale),
                                     cell(r.lambda),
                                     cell(r.lambda_err),
                                     cell(r.zbar),
                                     cell(r.zbar_err),
                                     cell(r.tau_d_f),
                                     cell(r.tau_d_f_err),
                                     cell(r.tc_elastic_fraction),
                                     cell(r.contact_time_fraction),
                                     cell(r.guard_dissipation_fraction),
                                     r.regime,
                                     std::to_string(r.seeds)};
    s += join(c) + "\n";
  }
  return s;
}

// ---------------------------------------------------------------------------------------------

json heatmap_to_json(const HeatmapDesc& d) {
  json j;
  j["title"] = d.title;
  j["xlabel"] = d.xlabel;
  j["ylabel"] = d.ylabel;
  j["zlabel"] = d.zlabel;
  j["x"] = d.x;
  j["y"] = d.y;
  j["logx"] = d.logx;
  j["logy"] = d.logy;
  j["scale"] = d.scale == HeatmapDesc::Scale::Sequential ? "sequential"
               : d.scale == HeatmapDesc::Scale::Diverging ? "diverging" : "categorical";
  j["log_z"] = d.log_z;
  j["centre"] = d.centre;
  j["contours"] = d.contours;
  j["categories"] = d.categories;
  j["flag_label"] = d.flag_label;
  j["panels"] = json::array();
  for (const auto& p : d.panels) {
    json z = json::array();
    for (double v : p.z) z.push_back(std::isfinite(v) ? json(v) : json());
    j["panels"].push_back({{"title", p.title}, {"z", z}, {"flagged", p.flagged}});
  }
  return j;
}

namespace {

// Relative error above which a cell is hatched.
constexpr double kFlagRelErr = 0.05;

struct FieldDef {
  const char* key;      // file stem and CSV column
  const char* symbol;   // for titles
  const char* zlabel;   // colour bar title with units
  bool log_z;
};
const FieldDef kFields[] = {
    {"lambda", "λ", "λ  (in units of A₀Γ)", false},
    {"zbar", "Z̄", "Z̄  (in units of A₀Γ)", false},
    {"tau_d_f", "τ_D f", "τ_D f  (τ_D in plate periods)", true},
};

double field(const MapRow& r, const std::string& k, bool err) {
  if (k == "lambda") return err ? r.lambda_err : r.lambda;
  if (k == "zbar") return err ? r.zbar_err : r.zbar;
  return err ? r.tau_d_f_err : r.tau_d_f;
}

bool above_flag(double v, double e) { return std::isfinite(v) && std::isfinite(e) && std::fabs(e) > kFlagRelErr * std::fabs(v); }


// The paper's claims checked over the plane: in the fluidised state λ converges to a constant and
// τ_D f ∝ Γ (per law, N, g: power-law exponents of λ and τ_D f against Γ over the fluidised rows with
// Γ >= 5), and where VDRC and CRC part (λ_VDRC / λ_CRC per g over the cells where both are fluidised: the
// largest ratio and the Γ where it exceeds 1.1).
json map_claims(const MapGrid& grid, const std::vector<MapRow>& rows) {
  json out = json::object();
  json fl = json::array();
  for (const auto& law : grid.laws)
    for (int n : grid.ns)
      for (double g : grid.g_scales) {
        std::vector<double> x, l, le, t, te;
        for (const auto& r : rows)
          if (r.law == law && r.n == n && r.g_scale == g && r.regime == "fluidised" && r.gamma >= 5) {
            x.push_back(r.gamma);
            l.push_back(r.lambda), le.push_back(std::isfinite(r.lambda_err) ? r.lambda_err : 0);
            t.push_back(r.tau_d_f), te.push_back(std::isfinite(r.tau_d_f_err) ? r.tau_d_f_err : 0);
          }
        json e = {{"law", law}, {"n", n}, {"g_scale", g}, {"fluidised_gammas_ge_5", x}};
        if (x.size() >= 2) {
          const auto fl_l = analysis::fit_power_law(x, l, le), fl_t = analysis::fit_power_law(x, t, te);
          e["lambda_exponent"] = fl_l.ok ? fl_l.slope : NAN;
          e["lambda_exponent_err"] = fl_l.ok ? fl_l.slope_err : NAN;
          e["tau_d_f_exponent"] = fl_t.ok ? fl_t.slope : NAN;
          e["tau_d_f_exponent_err"] = fl_t.ok ? fl_t.slope_err : NAN;
        }
        fl.push_back(e);
      }
  out["fluidised_power_laws"] = fl;
  json part = json::array();
  for (int n : grid.ns)
    for (double g : grid.g_scales) {
      // Only cells where both laws are fluidised: a condensed or guard-set λ near 0 makes any ratio large.
      double best = NAN, best_gamma = NAN;
      std::vector<double> parted;
      for (double gm : grid.gammas) {
        const MapRow *v = nullptr, *c = nullptr;
        for (const auto& r : rows)
          if (r.n == n && r.g_scale == g && r.gamma == gm && r.regime == "fluidised") {
            if (r.law == "vdrc") v = &r;
            if (r.law == "crc") c = &r;
          }
        if (!v || !c || !(c->lambda > 0)) continue;
        const double q = v->lambda / c->lambda;
        if (!(q <= best)) best = q, best_gamma = gm;
        if (q > 1.1) parted.push_back(gm);
      }
      if (std::isfinite(best))
        part.push_back({{"n", n}, {"g_scale", g}, {"max_ratio_fluidised", best}, {"max_ratio_gamma", best_gamma},
                        {"gammas_ratio_above_1.1", parted}});
    }
  out["vdrc_over_crc"] = part;
  return out;
}

}  // namespace

MapOutcome write_map_folder(const fs::path& dir, const MapGrid& grid, const json& base_params,
                            const std::vector<json>& records, const std::string& command, const HeatmapHook& heatmap,
                            const json& extra) {
  io::ensure_writable_dir(dir);
  MapOutcome out;
  const std::vector<MapRow> rows = map_rows(grid, records);
  out.rows = rows.size();
  io::write_atomic(dir / "map.csv", map_csv(rows));

  const std::size_t nx = grid.gammas.size(), ny = grid.g_scales.size();
  auto index_of = [&](const MapRow& r) -> std::size_t {
    const auto ix = std::find(grid.gammas.begin(), grid.gammas.end(), r.gamma) - grid.gammas.begin();
    const auto iy = std::find(grid.g_scales.begin(), grid.g_scales.end(), r.g_scale) - grid.g_scales.begin();
    return static_cast<std::size_t>(iy) * nx + static_cast<std::size_t>(ix);
  };
  auto blank = [&] {
    HeatmapDesc d;
    d.x = grid.gammas;
    d.y = grid.g_scales;
    d.xlabel = "Γ = A₀ω²/g";
    d.ylabel = "g / g₀";
    d.flag_label = "hatched: error > 5 %";
    d.text["Software"] = std::string("microbed ") + MICROBED_VERSION;
    d.text["microbed.params"] = base_params.dump();
    d.text["microbed.command"] = command;
    return d;
  };
  std::vector<std::pair<std::string, HeatmapDesc>> maps;
  const bool have_ratio = std::find(grid.laws.begin(), grid.laws.end(), "crc") != grid.laws.end() &&
                          std::find(grid.laws.begin(), grid.laws.end(), "vdrc") != grid.laws.end();
  for (std::size_t k = 0; k < grid.ns.size(); ++k) {
    const int n = grid.ns[k];
    const std::string suffix = k == 0 ? "" : fmt::format("_n{}", n);
    std::map<std::string, std::vector<const MapRow*>> by_law;
    for (const auto& r : rows)
      if (r.n == n) by_law[r.law].push_back(&r);
    for (const auto& law : grid.laws)
      for (const FieldDef& f : kFields) {
        HeatmapDesc d = blank();
        d.title = fmt::format("{} over (Γ, g), {}, N = {}", f.symbol, law, n);
        d.zlabel = f.zlabel;
        d.log_z = f.log_z;
        HeatmapPanel p;
        p.z.assign(nx * ny, NAN);
        p.flagged.assign(nx * ny, 0);
        for (const MapRow* r : by_law[law]) {
          const std::size_t i = index_of(*r);
          p.z[i] = field(*r, f.key, false);
          p.flagged[i] = above_flag(p.z[i], field(*r, f.key, true));
        }
        d.panels.push_back(std::move(p));
        maps.emplace_back(fmt::format("{}_{}{}.png", f.key, law, suffix), std::move(d));
      }
    if (have_ratio) {
      HeatmapDesc d = blank();
      d.title = fmt::format("λ_VDRC / λ_CRC over (Γ, g), N = {}", n);
      d.zlabel = "λ_VDRC / λ_CRC  (ratio)";
      d.scale = HeatmapDesc::Scale::Diverging;
      d.centre = 1;
      d.contours = {1.1, 1.5, 2};
      HeatmapPanel p;
      p.z.assign(nx * ny, NAN);
      p.flagged.assign(nx * ny, 0);
      std::map<std::size_t, const MapRow*> crc;
      for (const MapRow* r : by_law["crc"]) crc[index_of(*r)] = r;
      for (const MapRow* v : by_law["vdrc"]) {
        const std::size_t i = index_of(*v);
        auto it = crc.find(i);
        if (it == crc.end()) continue;
        const MapRow* c = it->second;
        if (!(c->lambda > 0) || !std::isfinite(v->lambda)) continue;
        p.z[i] = v->lambda / c->lambda;
        // Relative errors add in quadrature for a ratio of independent estimates.
        const double rel = std::hypot(v->lambda_err / v->lambda, c->lambda_err / c->lambda);
        p.flagged[i] = std::isfinite(rel) && rel > kFlagRelErr;
      }
      d.panels.push_back(std::move(p));
      maps.emplace_back(fmt::format("ratio{}.png", suffix), std::move(d));
    }
    {
      HeatmapDesc d = blank();
      d.title = fmt::format("Regime over (Γ, g), N = {}", n);
      d.zlabel = "regime";
      d.scale = HeatmapDesc::Scale::Categorical;
      d.categories = regime_names();
      d.flag_label = "hatched: error of λ > 5 %";
      for (const auto& law : grid.laws) {
        HeatmapPanel p;
        p.title = law;
        p.z.assign(nx * ny, NAN);
        p.flagged.assign(nx * ny, 0);
        for (const MapRow* r : by_law[law]) {
          const std::size_t i = index_of(*r);
          const auto& names = regime_names();
          p.z[i] = static_cast<double>(std::find(names.begin(), names.end(), r->regime) - names.begin());
          p.flagged[i] = above_flag(r->lambda, r->lambda_err);
        }
        d.panels.push_back(std::move(p));
      }
      maps.emplace_back(fmt::format("regime{}.png", suffix), std::move(d));
    }
  }

  json plots = json::array();
  for (const auto& [file, d] : maps) {
    bool written = false;
    if (heatmap) {
      try {
        heatmap(d, (dir / file).string());
        written = true;
        out.pngs.push_back(file);
      } catch (const std::exception& e) {
        out.png_failures.push_back(fmt::format("{}: {}", file, e.what()));
      }
    }
    plots.push_back({{"png", file}, {"title", d.title}, {"written", written}});
  }

  json m = extra;
  m["command"] = command;
  m["version"] = MICROBED_VERSION;
  m["grid"] = grid.to_json();
  m["base_params"] = base_params;
  m["rows"] = rows.size();
  m["columns"] = std::vector<std::string>(std::begin(kMapColumns), std::end(kMapColumns));
  json regimes = json::object();
  for (const auto& name : regime_names()) regimes[name] = 0;
  for (const auto& r : rows) regimes[r.regime] = regimes[r.regime].get<int>() + 1;
  m["regime_counts"] = regimes;
  m["results"] = map_claims(grid, rows);
  m["regime_rules"] = {
      {"guard-set", fmt::format("tc_elastic_fraction > {} or guard_dissipation_fraction > {}", kGuardCollisionShare,
                                kGuardDissipationShare)},
      {"locked", fmt::format("else contact_time_fraction > {} or lambda < {}", kLockedContactShare, kLockedLambda)},
      {"condensed", fmt::format("else lambda < {}", kCondensedLambda)},
      {"fluidised", "otherwise"}};
  m["hatched"] = fmt::format("relative error above {} (ratio: the two λ errors in quadrature)", kFlagRelErr);
  m["plots"] = plots;
  m["pngs_written"] = static_cast<bool>(heatmap) && out.png_failures.empty();
  io::write_atomic(dir / "manifest.json", m.dump(2) + "\n");
  return out;
}

// ---------------------------------------------------------------------------------------------
bool is_map_folder(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "map.json", ec);
}

CollectedMap collect_map_folders(const std::vector<std::string>& dirs, const char* command) {
  CollectedMap c;
  std::map<std::size_t, json> by_index;
  std::set<std::string> shards;
  for (const auto& d : dirs) {
    if (!is_map_folder(d)) throw cli::UsageError(fmt::format("{}: no map.json (not a map folder)", d));
    json m;
    try {
      m = json::parse(io::read_file(fs::path(d) / "map.json"));
      (void)MapGrid::from_json(m.at("grid"));
    } catch (const json::exception& e) {
      throw cli::UsageError(fmt::format("{}/map.json: not a map plan: {}", d, e.what()));
    }
    if (c.plan.is_null()) {
      c.plan = m;
      c.grid = MapGrid::from_json(m["grid"]);
      c.base_params = m.value("base_params", json::object());
      c.total = m.value("total_points", std::size_t{0});
    } else if (m["grid"] != c.plan["grid"] || m.value("base_hash", "") != c.plan.value("base_hash", "") ||
               m.value("total_points", std::size_t{0}) != c.total) {
      throw cli::UsageError(fmt::format("{}: a different map than {} (grid or fixed options differ)", d, dirs[0]));
    }
    if (!shards.insert(m.value("shard", "")).second)
      std::fprintf(stderr, "microbed %s: note: shard %s given twice\n", command, m.value("shard", "").c_str());
    std::map<std::string, json> recs;
    for (auto& r : read_point_records(d)) {
      // The key first: json's operator= takes its argument by value, and C++17 evaluates the right side
      // of an assignment first, so `recs[key(r)] = std::move(r)` would read a moved-from r.
      const std::string key = r.value("hash", "") + "#" + std::to_string(r.value("index", std::size_t{0}));
      recs[key] = std::move(r);
    }
    for (const auto& p : m.value("points", json::array())) {
      const std::size_t idx = p.at("index");
      const std::string h = p.at("hash");
      auto it = recs.find(h + "#" + std::to_string(idx));
      if (it == recs.end()) continue;  // not finished in that folder
      auto [pos, fresh] = by_index.emplace(idx, it->second);
      if (!fresh && pos->second.value("hash", "") != h)
        throw cli::UsageError(fmt::format("point {} has different parameters in two folders", idx));
    }
  }
  std::vector<std::size_t> missing;
  for (std::size_t i = 0; i < c.total; ++i)
    if (!by_index.count(i)) missing.push_back(i);
  c.missing = missing.size();
  if (!missing.empty()) report_missing_points(command, missing, c.total, shards);
  for (auto& [i, r] : by_index) c.records.push_back(std::move(r));
  return c;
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

// ---------------------------------------------------------------------------------------------
SweepOutcome run_map_figure(const fs::path& dir, const fs::path& cache, bool quick, int jobs, bool quiet,
                            const HeatmapHook& heatmap, json& results) {
  MapArgs a;
  a.quick = quick;
  const MapPlan plan = plan_map(a);
  SweepOptions so;
  so.jobs = jobs;
  so.out = cache;
  so.index_in_name = false;
  so.quiet = quiet;
  so.label = "figures (map)";
  so.runner = map_point;
  if (!quiet) std::fprintf(stderr, "figures: the (Γ, g) map, %zu runs\n", plan.points.size());
  SweepOutcome res = run_sweep(plan.points, so);
  if (res.interrupted) return res;
  std::vector<std::string> cmd{"microbed", "map"};
  cmd.insert(cmd.end(), plan.grid_args.begin(), plan.grid_args.end());
  cmd.insert(cmd.end(), plan.fixed_args.begin(), plan.fixed_args.end());
  cmd.insert(cmd.end(), {"--out", dir.string()});
  const json extra = {{"figure", "fig9_map"},
                      {"title", "Beyond the paper: the (Γ, g) phase map of λ, Z̄, τ_D f and the regime, CRC and VDRC"},
                      {"quick", quick},
                      {"points", res.records.size()},
                      {"total_points", plan.points.size()},
                      {"note", "made by `microbed figures`; `command` is the equivalent map command"}};
  const MapOutcome mo = write_map_folder(dir, plan.grid, params_to_json(plan.base), res.records, join(cmd, " "), heatmap, extra);
  const json m = json::parse(io::read_file(dir / "manifest.json"));
  results = {{"regime_counts", m["regime_counts"]}, {"results", m["results"]}, {"pngs", mo.pngs}};
  for (const auto& f : mo.png_failures) res.errors.push_back("fig9_map PNG " + f);
  return res;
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

int map_main(int argc, char** argv, const Plotters& plotters) {
  CLI::App app{"The (Γ, g) phase map: λ, Z̄, τ_D f and the regime over the plane, per law and N.", "microbed map"};
  MapArgs args;
  add_map_options(app, args);
  std::string out, shard_text = "1/1";
  std::vector<std::string> from;
  int jobs = 0;
  bool quiet = false;
  app.add_option("--out", out, "map folder: points/, map.json, map.csv, PNGs, manifest.json; resumes when it exists")
      ->required()
      ->type_name("DIR")
      ->check(cli::non_empty("a folder name"));
  app.add_option("--jobs,-j", jobs, "points run at once (default 0 = all cores)")
      ->type_name("INT")
      ->check(cli::non_empty("an integer >= 0 (0 = all cores)"));
  app.add_option("--shard", shard_text, "run only the K-th of M disjoint parts of the grid (default 1/1)")->type_name("K/M");
  app.add_option("--from", from, "build the map folder from these shard folders instead of running")
      ->type_name("DIR")
      ->expected(1, -1);
  app.add_flag("--quiet,-q", quiet, "no progress on stderr");
  SlurmArgs slurm;  // its --allow-partial serves --from too
  add_slurm_options(app, slurm);
  app.get_option("--allow-partial")
      ->description("with --from, or in the Slurm merge step: write the map even when points are missing");
  app.footer(R"(
Every (law, N, Γ, g, seed) is a sweep point: DIR/points/ keeps each finished point (atomically), so rerunning
the same command resumes and reuses every finished point. --shard K/M runs the points with index % M == K-1
into its own folder; `microbed merge DIR_1 ... DIR_M --out FILE.csv` writes the map's table from the shard
folders and `microbed map --from DIR_1 ... DIR_M --out DIR` the whole map folder (CSV, PNGs, manifest).
--slurm-script FILE (--slurm-submit) writes (and submits) a Slurm job array of M shards (--slurm-tasks M)
and its merge step (`map --from` the shard folders into DIR) instead of running here; see docs/STUDY.md.
Regimes (guard-set, locked, condensed, fluidised) and every column: docs/STUDY.md.
Exit status: 0 done, 1 some point failed or is missing, 2 usage error, 130 interrupted (resumable).)");
  if (auto rc = cli::parse(app, argc, argv, "map")) return *rc;
  return cli::guarded_main("map", [&]() -> int {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    const std::string command = "microbed " + join_args(argc, argv);
    if (jobs < 0) throw cli::UsageError(fmt::format("--jobs {}: must be >= 0 (0 = all cores)", jobs));
    const bool allow_partial = slurm.allow_partial;
    if (!from.empty()) {
      SlurmArgs rest = slurm;  // --allow-partial belongs to --from here; every other Slurm option does not
      rest.allow_partial = false;
      if (rest.active()) throw cli::UsageError("--from does not go with --slurm-script/--slurm-submit");
      check_slurm_args(rest);
      const bool grid_given = args.gammas_given || args.g_scales_given || args.laws_given || args.ns_given || args.seeds_given || args.quick || !args.run.given.empty() ||
                              args.run.preset_given || args.run.config_given || shard_text != "1/1";
      if (grid_given)
        throw cli::UsageError("--from takes the grid and the run options from the shard folders: give only --from, "
                              "--out, --allow-partial, --quiet");
      for (const auto& d : from)
        if (fs::weakly_canonical(d) == fs::weakly_canonical(out))
          throw cli::UsageError(fmt::format("--out '{}': must not be one of the --from folders", out));
      CollectedMap c = collect_map_folders(from, "map");
      if (c.missing > 0 && !allow_partial) return 1;
      cli::usable_out_dir("--out", out);
      const MapOutcome mo = write_map_folder(out, c.grid, c.base_params, c.records, command, plotters.heatmap,
                                             {{"from", from}, {"points", c.records.size()},
                                              {"total_points", c.total}, {"quick", c.plan.value("quick", false)}});
      if (!quiet)
        std::fprintf(stderr, "map: %zu points from %zu folders -> %zu rows, %zu PNGs in %s\n", c.records.size(),
                     from.size(), mo.rows, mo.pngs.size(), out.c_str());
      for (const auto& f : mo.png_failures) std::fprintf(stderr, "microbed map: PNG failed: %s\n", f.c_str());
      return mo.png_failures.empty() ? 0 : 1;
    }
    if (allow_partial && !slurm.active())
      throw cli::UsageError("--allow-partial goes with --from or with --slurm-script/--slurm-submit");
    check_slurm_args(slurm);
    const MapPlan plan = plan_map(args);
    if (slurm.active()) {
      if (app.count("--shard"))
        throw cli::UsageError("--shard does not go with --slurm-script/--slurm-submit (the array makes the shards)");
      return slurm_main(map_slurm_job(app, slurm, out, jobs, plan.points.size()), slurm);
    }
    const Shard shard = parse_shard(shard_text);
    std::vector<SweepPoint> mine;
    for (const auto& p : plan.points)
      if (in_shard(p.index, shard)) mine.push_back(p);
    cli::usable_out_dir("--out", out);
    const fs::path dir(out);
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
    for (const auto& p : mine) m["points"].push_back({{"index", p.index}, {"hash", p.hash}, {"label", p.label()}});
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
                     out.c_str());
    }
    io::write_atomic(mf, m.dump(2) + "\n");
    if (!quiet)
      std::fprintf(stderr, "map: %zu points (%zu laws x %zu N x %zu Γ x %zu g x %zu seeds), %zu in shard %d/%d, %d jobs\n",
                   plan.points.size(), plan.grid.laws.size(), plan.grid.ns.size(), plan.grid.gammas.size(),
                   plan.grid.g_scales.size(), plan.grid.seeds.size(), mine.size(), shard.k, shard.m,
                   jobs > 0 ? jobs : static_cast<int>(std::thread::hardware_concurrency()));
    SweepOptions so;
    so.jobs = jobs;
    so.out = dir;
    so.quiet = quiet;
    so.label = "map";
    so.runner = map_point;
    const SweepOutcome res = run_sweep(mine, so);
    if (res.interrupted) {
      std::fprintf(stderr, "microbed map: interrupted; %zu of %zu points are finished; rerun the same command to resume\n",
                   res.records.size(), mine.size());
      return 130;
    }
    for (const auto& e : res.errors) std::fprintf(stderr, "microbed map: %s\n", e.c_str());
    const double wall = std::chrono::duration<double>(clock::now() - t0).count();
    if (shard.m > 1) {
      if (!quiet)
        std::fprintf(stderr,
                     "map: shard %d/%d: %zu computed, %zu reused, %zu failed in %.1f s; combine the shard folders "
                     "with `microbed map --from DIR... --out DIR` or `microbed merge DIR... --out FILE.csv`\n",
                     shard.k, shard.m, res.computed, res.reused, res.errors.size(), wall);
      return res.errors.empty() ? 0 : 1;
    }
    const MapOutcome mo = write_map_folder(
        dir, plan.grid, params_to_json(plan.base), res.records, command, plotters.heatmap,
        {{"quick", plan.quick}, {"points", res.records.size()}, {"total_points", plan.points.size()},
         {"computed", res.computed}, {"reused", res.reused}, {"wall_s", wall},
         {"jobs", jobs > 0 ? jobs : static_cast<int>(std::thread::hardware_concurrency())},
         {"errors", res.errors}});
    if (!quiet) {
      std::fprintf(stderr, "map: %zu computed, %zu reused, %zu failed in %.1f s -> %zu rows, %zu PNGs in %s\n",
                   res.computed, res.reused, res.errors.size(), wall, mo.rows, mo.pngs.size(), out.c_str());
      if (!plotters.heatmap)
        std::fprintf(stderr, "map: PNG heat maps NOT produced (this executable has no renderer hook); data in %s/map.csv\n",
                     out.c_str());
    }
    for (const auto& f : mo.png_failures) std::fprintf(stderr, "microbed map: PNG failed: %s\n", f.c_str());
    return res.errors.empty() && mo.png_failures.empty() ? 0 : 1;
  });
}

}  // namespace microbed::study
