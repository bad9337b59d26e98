// `microbed map`: the (Γ, g) phase map on the sweep machinery. See map.hpp and docs/STUDY.md.
#include "microbed/map.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <thread>

#include "microbed/analysis.hpp"
#include "microbed/io.hpp"
#include "microbed/law_table.hpp"

namespace microbed::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string join(const std::vector<std::string>& v, const char* sep = ",") {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

// A number list of a grid option in any order, returned sorted (increasing), each value checked by `ok`
// (which returns the problem or ""); a value given twice is refused.
std::vector<double> grid_list(const char* opt, const std::string& spec,
                              const std::function<std::string(double)>& ok) {
  std::vector<double> v;
  try {
    v = parse_number_list(spec);
  } catch (const cli::UsageError& e) {
    throw cli::UsageError(fmt::format("{} '{}': {}", opt, spec, e.what()));
  }
  for (double x : v) {
    const std::string why = ok(x);
    if (!why.empty())
      throw cli::UsageError(fmt::format("{} '{}': {} (got {})", opt, spec, why, format_number(x)));
  }
  std::sort(v.begin(), v.end());
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] == v[i - 1])
      throw cli::UsageError(
          fmt::format("{} '{}': {} is given twice; each value once", opt, spec, format_number(v[i])));
  return v;
}

}  // namespace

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
  const std::pair<const char*, const char*> replaced[] = {{"gamma", "--gammas"},
                                                          {"g-scale", "--g-scales"},
                                                          {"law", "--laws"},
                                                          {"n", "--ns"},
                                                          {"seed", "--seeds"}};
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
  if (!a.laws_given) a.laws = fmt::format("{},{}", law_name(Law::Crc), law_name(Law::Vdrc));
  if (!a.ns_given) a.ns = "10";
  if (a.laws.empty())
    throw cli::UsageError(
        fmt::format("--laws '': empty list of laws; allowed: {}", law_names(", ", LawSet::Map)));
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
    if (!law || !law_entry(*law).in_map)
      throw cli::UsageError(fmt::format("--laws '{}': '{}' is not a law of the map; allowed: {}{}", a.laws, s,
                                        law_names(", ", LawSet::Map), law ? "" : law_suggestion(s)));
    const std::string name(law_name(*law));  // as the runs' JSON spells it, whatever the lookup accepted
    if (std::find(g.laws.begin(), g.laws.end(), name) != g.laws.end())
      throw cli::UsageError(fmt::format("--laws '{}': '{}' is given twice", a.laws, s));
    g.laws.push_back(name);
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
  plan.grid_args = {"--laws",  join(g.laws), "--ns",   join(ns),  "--gammas",
                    join(gam), "--g-scales", join(gs), "--seeds", std::to_string(g.seeds.size())};
  // Grid order: law, n, gamma, g-scale, seed (seed fastest, so a cell's seeds are neighbours).
  const std::vector<GridAxis> axes{
      {"law", g.laws}, {"n", ns}, {"gamma", gam}, {"g-scale", gs}, {"seed", seeds}};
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
  c.insert(c.end(),
           {"--shard", fmt::format("{}/{}", s.k, s.m), "--jobs", std::to_string(jobs), "--out", dir});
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
      (std::isfinite(in.guard_dissipation_fraction) &&
       in.guard_dissipation_fraction > kGuardDissipationShare))
    return "guard-set";
  if (in.contact_time_fraction > kLockedContactShare ||
      (std::isfinite(in.lambda) && in.lambda < kLockedLambda))
    return "locked";
  if (!std::isfinite(in.lambda) || in.lambda < kCondensedLambda) return "condensed";
  return "fluidised";
}

std::vector<MapRow> map_rows(const MapGrid& g, const std::vector<json>& records) {
  return map_rows(g, point_records(records));
}

std::vector<MapRow> map_rows(const MapGrid& g, const std::vector<PointRecord>& records) {
  // Cell of a record from its grid coordinates (the option texts the point was made from).
  auto find_d = [](const std::vector<double>& v, const std::string& s) -> long {
    const double x = std::strtod(s.c_str(), nullptr);
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i] == x) return static_cast<long>(i);
    return -1;
  };
  const std::size_t nl = g.laws.size(), nn = g.ns.size(), ng = g.gammas.size(), nq = g.g_scales.size();
  std::vector<std::vector<const PointRecord*>> cells(nl * nn * ng * nq);
  for (const PointRecord& r : records) {
    if (r.grid.empty() || !r.has_result) continue;
    const auto coord = [&r](const char* k) {
      const auto it = r.grid.find(k);
      return it == r.grid.end() ? std::string() : it->second;
    };
    const auto law_it = std::find(g.laws.begin(), g.laws.end(), coord("law"));
    const long il = law_it == g.laws.end() ? -1 : law_it - g.laws.begin();
    long in = -1;
    const int n = std::atoi(coord("n").c_str());
    for (std::size_t i = 0; i < nn; ++i)
      if (g.ns[i] == n) in = static_cast<long>(i);
    const long ig = find_d(g.gammas, coord("gamma")), iq = find_d(g.g_scales, coord("g-scale"));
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
          const SeedStat l = over_seeds(v, &Observables::lambda), z = over_seeds(v, &Observables::zbar),
                         t = over_seeds(v, &Observables::tau_d_f);
          row.lambda = l.mean, row.lambda_err = l.err;
          row.zbar = z.mean, row.zbar_err = z.err;
          row.tau_d_f = t.mean, row.tau_d_f_err = t.err;
          row.tc_elastic_fraction = over_seeds(v, &Observables::tc_elastic_fraction).mean;
          row.contact_time_fraction = over_seeds(v, &Observables::contact_time_fraction).mean;
          // Not every engine reports the guard's share of the dissipation: absent -> NaN (an empty cell).
          row.guard_dissipation_fraction = over_seeds(v, &Observables::guard_dissipation_fraction).mean;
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
  std::string s = io::csv_row(head);
  for (const auto& r : rows) {
    const std::vector<std::string> c{r.law,
                                     std::to_string(r.n),
                                     csv_number(r.gamma),
                                     csv_number(r.g_scale),
                                     csv_number(r.lambda),
                                     csv_number(r.lambda_err),
                                     csv_number(r.zbar),
                                     csv_number(r.zbar_err),
                                     csv_number(r.tau_d_f),
                                     csv_number(r.tau_d_f_err),
                                     csv_number(r.tc_elastic_fraction),
                                     csv_number(r.contact_time_fraction),
                                     csv_number(r.guard_dissipation_fraction),
                                     r.regime,
                                     std::to_string(r.seeds)};
    s += io::csv_row(c);
  }
  return s;
}

namespace {

// Relative error above which a cell is hatched.
constexpr double kFlagRelErr = 0.05;

struct FieldDef {
  const char* key;     // file stem and CSV column
  const char* symbol;  // for titles
  const char* zlabel;  // colour bar title with units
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

bool above_flag(double v, double e) {
  return std::isfinite(v) && std::isfinite(e) && std::fabs(e) > kFlagRelErr * std::fabs(v);
}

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
            if (r.law == law_name(Law::Vdrc)) v = &r;
            if (r.law == law_name(Law::Crc)) c = &r;
          }
        if (!v || !c || !(c->lambda > 0)) continue;
        const double q = v->lambda / c->lambda;
        if (!(q <= best)) best = q, best_gamma = gm;
        if (q > 1.1) parted.push_back(gm);
      }
      if (std::isfinite(best))
        part.push_back({{"n", n},
                        {"g_scale", g},
                        {"max_ratio_fluidised", best},
                        {"max_ratio_gamma", best_gamma},
                        {"gammas_ratio_above_1.1", parted}});
    }
  out["vdrc_over_crc"] = part;
  return out;
}

}  // namespace

MapOutcome write_map_folder(const fs::path& dir, const MapGrid& grid, const json& base_params,
                            const std::vector<json>& records, const std::string& command,
                            const HeatmapHook& heatmap, const json& extra) {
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
  const std::string crc_name(law_name(Law::Crc)), vdrc_name(law_name(Law::Vdrc));
  const bool have_ratio = std::find(grid.laws.begin(), grid.laws.end(), crc_name) != grid.laws.end() &&
                          std::find(grid.laws.begin(), grid.laws.end(), vdrc_name) != grid.laws.end();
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
      for (const MapRow* r : by_law[crc_name]) crc[index_of(*r)] = r;
      for (const MapRow* v : by_law[vdrc_name]) {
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
      {"guard-set", fmt::format("tc_elastic_fraction > {} or guard_dissipation_fraction > {}",
                                kGuardCollisionShare, kGuardDissipationShare)},
      {"locked",
       fmt::format("else contact_time_fraction > {} or lambda < {}", kLockedContactShare, kLockedLambda)},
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
      throw cli::UsageError(
          fmt::format("{}: a different map than {} (grid or fixed options differ)", d, dirs[0]));
    }
    if (!shards.insert(m.value("shard", "")).second)
      std::fprintf(stderr, "microbed %s: note: shard %s given twice\n", command,
                   m.value("shard", "").c_str());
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
  const json extra = {
      {"figure", "fig9_map"},
      {"title", "Beyond the paper: the (Γ, g) phase map of λ, Z̄, τ_D f and the regime, CRC and VDRC"},
      {"quick", quick},
      {"points", res.records.size()},
      {"total_points", plan.points.size()},
      {"note", "made by `microbed figures`; `command` is the equivalent map command"}};
  const MapOutcome mo = write_map_folder(dir, plan.grid, params_to_json(plan.base), res.records,
                                         join(cmd, " "), heatmap, extra);
  const json m = json::parse(io::read_file(dir / "manifest.json"));
  results = {{"regime_counts", m["regime_counts"]}, {"results", m["results"]}, {"pngs", mo.pngs}};
  for (const auto& f : mo.png_failures) res.errors.push_back("fig9_map PNG " + f);
  return res;
}

}  // namespace microbed::study
