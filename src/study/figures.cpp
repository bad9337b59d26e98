// `microbed figures [--quick] --out DIR`: the data of the paper's figures 3–8, the Bizon-law comparison
// and the Z̄ and τ_D f versions, as CSV + manifest per figure, plus plots.json and PNGs through the
// plot hook (sweep.hpp). Every run is a sweep point cached by its parameters in DIR/cache, so a rerun
// (or an interrupted run) recomputes only what is missing. See docs/STUDY.md for the plan and grids.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "microbed/analysis.hpp"
#include "microbed/io.hpp"
#include "microbed/map.hpp"
#include "microbed/options.hpp"
#include "microbed/study.hpp"
#include "microbed/sweep.hpp"

namespace microbed::study {

namespace fs = std::filesystem;
using nlohmann::json;
namespace an = microbed::analysis;

namespace {

// Tag of the spectrum runs (part of their hash: bump it when the spectrum record changes).
const char* kSpectrumTag = "spectrum-v2";

struct Config {
  bool quick = false;
  std::vector<double> gammas;    // figs 5, 6, Bizon
  std::vector<double> gammas7;   // fig 7
  std::vector<double> g_scales;  // figs 5, 6
  std::vector<double> g_bizon;   // Bizon comparison
  std::vector<std::uint64_t> seeds;
  std::vector<double> crc_grid;  // r nodes of λ_c(r)
  double cycles = 5000, warmup = 30000, spectrum_cycles = 50000;
  int r_bins = 2000;  // PDF of r over [0,1]: bins of 5e-4
  double max_wall_s = 600;
  double g_micro = 1e-4, gamma_pdf = 10;
  int n_large = 30;
};

Config make_config(bool quick) {
  Config c;
  c.quick = quick;
  if (!quick) {
    c.gammas = {1.5, 2, 3, 5, 7, 10, 15, 20, 30, 50};
    c.gammas7 = {2, 3, 5, 7, 10, 15, 20, 30, 50};
    c.g_scales = {1, 1e-2, 1e-3, 1e-4};
    c.g_bizon = {1, 1e-2, 1e-4};
    c.seeds = {1, 2, 3, 4};
    // 1 − r log-spaced from 0.08 (r = ε = 0.92, the VDRC minimum) to 0.01 with 16 nodes (spacing in r
    // ≈ 0.006 near r = 0.96, about one sd of the VDRC PDF at 1e-4 g: λ_c(r) is strongly convex there and
    // linear interpolation needs it), then 0.995, 0.998, 0.999 for the r → 1 tail.
    for (double x : parse_number_list("log:0.01:0.08:16,0.005,0.002,0.001")) c.crc_grid.push_back(1 - x);
  } else {
    c.gammas = {3, 10, 30};
    c.gammas7 = {5, 10};
    c.g_scales = {1, 1e-4};
    c.g_bizon = {1e-4};
    c.seeds = {1, 2};
    for (double x : parse_number_list("log:0.01:0.08:6,0.002")) c.crc_grid.push_back(1 - x);
    c.cycles = 500;
    c.warmup = 3000;
    c.spectrum_cycles = 5000;
    c.r_bins = 1000;
    c.max_wall_s = 60;
  }
  std::sort(c.crc_grid.begin(), c.crc_grid.end());
  return c;
}

// ---------------------------------------------------------------------------------------------
// Point registry: every run the figures need, deduplicated by hash.
struct Registry {
  std::vector<SweepPoint> points;
  std::map<std::string, std::size_t> by_hash;
  std::string add(const Params& p, const std::string& tag = {}) {
    SweepPoint pt;
    pt.params = p;
    pt.tag = tag;
    pt.hash = point_hash(p, tag);
    auto it = by_hash.find(pt.hash);
    if (it != by_hash.end()) return pt.hash;
    pt.index = points.size();
    pt.coords = {{"law", std::string(law_name(p.law))},
                 {"n", std::to_string(p.n)},
                 {"g-scale", format_number(p.g_scale)},
                 {"gamma", format_number(p.gamma)},
                 {"seed", std::to_string(p.seed)}};
    if (p.law == Law::Crc) pt.coords.insert(pt.coords.begin() + 2, {"r", format_number(p.r_c)});
    if (!tag.empty()) pt.coords.emplace_back("tag", tag);
    by_hash[pt.hash] = points.size();
    points.push_back(pt);
    return pt.hash;
  }
};

Params base_params(const Config& c) {
  Params p;  // the paper's defaults: N = 10, ε = 0.92, A0 = d, t_c = 1e-5 s
  p.cycles = c.cycles;
  p.warmup = c.warmup;
  p.r_bins = c.r_bins;
  p.max_wall_s = c.max_wall_s;
  return p;
}
Params point(const Config& c, Law law, int n, double g, double gamma, std::uint64_t seed, double r = 0.92) {
  Params p = base_params(c);
  p.law = law;
  p.n = n;
  p.g_scale = g;
  p.gamma = gamma;
  p.seed = seed;
  p.r_c = r;
  return p;
}

// The runner: run_point, and for "spectrum" points also the spectrum and ACF of the r sequence.
json runner(const SweepPoint& pt, const RunOptions& opt) {
  if (pt.tag != kSpectrumTag) return run_point(pt, opt);
  RunOptions o = opt;
  o.keep_sequence = true;
  RunResult r = run_protocol(pt.params, o);
  json rec = point_record(pt, r);
  const auto& seq = r.measurement->r_sequence;
  const double cpc = pt.params.cycles > 0 ? static_cast<double>(r.collisions) / pt.params.cycles : 0;
  const std::size_t seg = std::max<std::size_t>(256, std::min<std::size_t>(65536, seq.size() / 16));
  const an::Spectrum s = an::power_spectrum(seq, seg);
  const an::Spectrum lb = an::log_binned(s, 200);
  const auto peaks = an::dominant_periods(s, 5, cpc, 0.0, 3);
  const auto ac = an::autocorrelation(seq, std::min<std::size_t>(seq.size() ? seq.size() - 1 : 0, 2000));
  SpectrumRecord sp;
  sp.n = seq.size();
  sp.truncated = r.measurement->r_sequence_truncated;
  sp.segment = s.segment;
  sp.segments = s.segments;
  sp.mean = s.mean;
  sp.variance = s.variance;
  sp.constant = s.constant;
  sp.collisions_per_cycle = cpc;
  sp.peak_to_median = an::peak_to_median(s);
  // Low-frequency shape: exponent b of PSD ∝ f^b for f < 0.01 per collision (0 = white, < 0 = red:
  // long correlations), and the integrated correlation time 1 + 2 Σ_{k=1}^{K} C(k), K = 2000.
  {
    std::vector<double> fx, py;
    for (std::size_t i = 0; i < lb.freq.size(); ++i)
      if (lb.freq[i] < 0.01) fx.push_back(lb.freq[i]), py.push_back(lb.power[i]);
    const an::LinearFit lf = an::fit_power_law(fx, py);
    sp.low_freq_exponent = lf.ok ? lf.slope : NAN;
    sp.low_freq_exponent_err = lf.ok ? lf.slope_err : NAN;
  }
  sp.freq = lb.freq;
  sp.power = lb.power;
  sp.acf = ac.c;
  {
    double tau = 1;
    for (std::size_t k = 1; k < ac.c.size(); ++k) tau += 2 * ac.c[k];
    sp.integrated_correlation_collisions = ac.constant ? 0.0 : tau;
  }
  for (const auto& p : peaks)
    sp.peaks.push_back({p.freq, p.period_collisions, p.period_cycles, p.power, p.prominence});
  rec["spectrum"] = sp.to_json();
  return rec;
}

// A CSV file: the header, then the rows.
struct Csv {
  std::vector<std::string> cols;
  std::vector<std::vector<std::string>> rows;
  std::string text() const {
    std::string s = io::csv_row(cols);
    for (const auto& r : rows) s += io::csv_row(r);
    return s;
  }
};

// Average PDF (densities over the full bins) over seeds.
struct Pdf {
  std::vector<double> edges, density;
  double mean = NAN, sd = NAN;
};
// `which`: PointRecord::pdf_r or pdf_v.
Pdf mean_pdf(const std::vector<const PointRecord*>& recs, std::optional<HistView> PointRecord::*which) {
  Pdf p;
  // The seeds' PDFs on one grid: the widest range (an automatic velocity range grows as needed, so seeds can
  // differ by doublings), the others widened to it; a PDF that cannot be put on it is left out.
  std::vector<HistView> views;
  for (const PointRecord* r : recs)
    if (const auto& v = r->*which; v && v->total > 0) views.push_back(*v);
  const HistView* widest = nullptr;
  for (const auto& v : views)
    if (!widest || v.hi - v.lo > widest->hi - widest->lo) widest = &v;
  int n = 0;
  for (const auto& v0 : views) {
    const int k = doublings_between(v0, *widest);
    if (k < 0) continue;
    const HistView v = widen(v0, k);
    if (p.density.empty()) {
      p.density.assign(v.bins, 0.0);
      for (int b = 0; b <= v.bins; ++b) p.edges.push_back(v.edge(b));
    }
    for (int b = 0; b < v.bins; ++b) p.density[b] += v.density[b];
    ++n;
  }
  if (n == 0) return p;
  for (double& d : p.density) d /= n;
  double m0 = 0, m1 = 0, m2 = 0;
  for (std::size_t b = 0; b < p.density.size(); ++b) {
    const double w = p.edges[b + 1] - p.edges[b], x = 0.5 * (p.edges[b] + p.edges[b + 1]);
    m0 += p.density[b] * w;
    m1 += p.density[b] * w * x;
    m2 += p.density[b] * w * x * x;
  }
  if (m0 > 0) {
    p.mean = m1 / m0;
    p.sd = std::sqrt(std::max(0.0, m2 / m0 - p.mean * p.mean));
  }
  return p;
}
// Moments of a PDF in units of `unit`: mean, sd, skewness, mode.
json moments(const Pdf& p, double unit) {
  double m0 = 0, m1 = 0, m2 = 0, m3 = 0, best = -1, mode = NAN;
  for (std::size_t b = 0; b < p.density.size(); ++b) {
    const double w = p.edges[b + 1] - p.edges[b], x = 0.5 * (p.edges[b] + p.edges[b + 1]) / unit;
    const double q = p.density[b] * w;
    m0 += q;
    m1 += q * x;
    if (p.density[b] > best) best = p.density[b], mode = x;
  }
  if (!(m0 > 0)) return json::object();
  const double mu = m1 / m0;
  for (std::size_t b = 0; b < p.density.size(); ++b) {
    const double w = p.edges[b + 1] - p.edges[b], x = 0.5 * (p.edges[b] + p.edges[b + 1]) / unit - mu;
    const double q = p.density[b] * w;
    m2 += q * x * x;
    m3 += q * x * x * x;
  }
  const double var = m2 / m0;
  return {{"mean", mu},
          {"sd", std::sqrt(var)},
          {"skewness", var > 0 ? (m3 / m0) / std::pow(var, 1.5) : 0.0},
          {"mode", mode}};
}
double total_variation(const Pdf& a, const Pdf& b) {
  if (a.density.size() != b.density.size() || a.density.empty()) return NAN;
  double s = 0;
  for (std::size_t i = 0; i < a.density.size(); ++i)
    s += std::abs(a.density[i] - b.density[i]) * (a.edges[i + 1] - a.edges[i]);
  return 0.5 * s;
}

// ---------------------------------------------------------------------------------------------
struct Output {
  fs::path dir;
  PlotHook plot;  // draws a PNG (the executable's plotter); empty: plot descriptions only
  json plots = json::array();
  json summary = json::object();
  json common;
  bool png = false;
  std::vector<std::string> png_failures;
  double t_start = 0;

  void figure(const std::string& name, const std::string& title, const std::string& claim,
              const std::vector<std::pair<std::string, Csv>>& files, const std::vector<PlotDesc>& plots_of,
              const json& params, const std::vector<std::string>& hashes, double cpu_s, const json& results) {
    const fs::path d = dir / name;
    io::ensure_writable_dir(d);
    json m;
    m["figure"] = name;
    m["title"] = title;
    m["claim"] = claim;
    m["version"] = MICROBED_VERSION;
    m["parameters"] = params;
    m["statistics"] = common;
    m["points"] = hashes;
    m["runs"] = hashes.size();
    m["run_wall_s_sum"] = cpu_s;
    m["files"] = json::array();
    m["results"] = results;
    for (const auto& [f, csv] : files) {
      io::write_atomic(d / f, csv.text());
      m["files"].push_back(f);
    }
    m["plots"] = json::array();
    int k = 0;
    for (PlotDesc pd : plots_of) {
      pd.text["version"] = MICROBED_VERSION;
      pd.text["figure"] = name;
      const std::string png_name = plots_of.size() == 1 ? "plot.png" : fmt::format("plot{}.png", ++k);
      json pj = plot_to_json(pd);
      pj["png"] = (d / png_name).string();
      bool made = false;
      if (plot) {
        try {
          plot(pd, (d / png_name).string());
          made = true;
        } catch (const std::exception& e) {
          png_failures.push_back(fmt::format("{}: {}", png_name, e.what()));
        }
      }
      pj["png_written"] = made;
      m["plots"].push_back({{"png", png_name}, {"written", made}, {"title", pd.title}});
      plots.push_back(pj);
    }
    io::write_atomic(d / "manifest.json", m.dump(2) + "\n");
    summary[name] = results;
  }
};

PlotSeries series(const std::string& name, const std::vector<double>& x, const std::vector<double>& y,
                  const std::vector<double>& e = {}, const std::string& style = "linemarkers") {
  PlotSeries s;
  s.name = name;
  // A histogram ("steps") keeps its empty bins (NaN, null in plots.json): the renderer takes each bin's
  // width from its neighbours' centres, so dropping them would widen the bins around a gap (a delta peak
  // of the CRC r PDF was drawn as a plateau 0.08 wide). Other styles drop points without a value.
  const bool keep_gaps = style == "steps";
  for (std::size_t i = 0; i < x.size(); ++i)
    if (keep_gaps || std::isfinite(y[i])) {
      s.x.push_back(x[i]);
      s.y.push_back(y[i]);
      if (!e.empty()) s.yerr.push_back(std::isfinite(e[i]) ? e[i] : 0.0);
    }
  s.style = style;
  return s;
}

std::string gname(double g) {
  return g == 1 ? "g" : fmt::format("{}g", format_number(g));
}

// ---------------------------------------------------------------------------------------------
// The study: its configuration, every run's record by hash, and the output. Each figure is one function
// of it (kFigures below); they only read records.
struct Study {
  Study(const Config& cfg, Output& out, std::map<std::string, PointRecord>& records)
      : c(cfg), o(out), rec(records), N2(cfg.n_large) {}
  const Config& c;
  Output& o;
  std::map<std::string, PointRecord>& rec;
  const int N = 10;                 // the paper's column
  const int N2;                     // fig 7's dense column
  std::optional<Params> spec_rand;  // fig 8's law random run (from the VDRC spectrum run's PDF)

  const PointRecord* get(const Params& p, const std::string& tag = {}) const {
    auto it = rec.find(point_hash(p, tag));
    return it == rec.end() ? nullptr : &it->second;
  }
  std::vector<const PointRecord*> seeds_of(Law law, int n, double g, double gm, double r = 0.92) const {
    std::vector<const PointRecord*> v;
    for (auto s : c.seeds)
      if (const PointRecord* j = get(point(c, law, n, g, gm, s, r))) v.push_back(j);
    return v;
  }
  Params spec_params(Law law, double g) const {
    Params p = point(c, law, N, g, c.gamma_pdf, c.seeds.front());
    p.cycles = c.spectrum_cycles;
    return p;
  }
};

// Law random drawing from the measured VDRC PDF of r in record `vd` (λ_rand); none when there is none.
std::optional<Params> random_from(const PointRecord* vd, Params p) {
  if (!vd || !vd->pdf_r) return std::nullopt;
  const HistView& v = *vd->pdf_r;
  if (v.total == 0) return std::nullopt;
  p.law = Law::Random;
  p.r_pdf_edges.clear();
  for (int b = 0; b <= v.bins; ++b) p.r_pdf_edges.push_back(v.edge(b));
  p.r_pdf_density = v.density;
  return p;
}
double wall_of(const std::vector<const PointRecord*>& v) {
  double s = 0;
  for (const PointRecord* j : v) s += j->result.wall_s;
  return s;
}
std::vector<std::string> hashes_of(const std::vector<const PointRecord*>& v) {
  std::vector<std::string> h;
  for (const PointRecord* j : v) h.push_back(j->hash);
  return h;
}

// Stage 1: every run that does not need another run's output.
void register_stage1(const Config& c, Registry& reg) {
  const int N = 10, N2 = c.n_large;
  auto spec_params = [&](Law law, double g) {
    Params p = point(c, law, N, g, c.gamma_pdf, c.seeds.front());
    p.cycles = c.spectrum_cycles;
    return p;
  };
  // figs 5, 6 (+ CRC reference): law × g × Γ × seed; N = 10.
  for (Law law : {Law::Vdrc, Law::Crc})
    for (double g : c.g_scales)
      for (double gm : c.gammas)
        for (auto s : c.seeds) reg.add(point(c, law, N, g, gm, s));
  // Bizon.
  for (double g : c.g_bizon)
    for (double gm : c.gammas)
      for (auto s : c.seeds) {
        reg.add(point(c, Law::Bizon, N, g, gm, s));
        reg.add(point(c, Law::Vdrc, N, g, gm, s));
      }
  // figs 3, 4: CRC and VDRC at 1e-4 g and at g, Γ = 10.
  for (Law law : {Law::Vdrc, Law::Crc})
    for (double g : {1.0, c.g_micro})
      for (auto s : c.seeds) reg.add(point(c, law, N, g, c.gamma_pdf, s));
  // fig 7: VDRC for N = 10, 30 and the CRC r grid.
  for (int n : {N, N2})
    for (double gm : c.gammas7)
      for (auto s : c.seeds) {
        reg.add(point(c, Law::Vdrc, n, c.g_micro, gm, s));
        for (double r : c.crc_grid) reg.add(point(c, Law::Crc, n, c.g_micro, gm, s, r));
      }
  // fig 8: spectra (longer runs), VDRC at 1e-4 g and at g, CRC at 1e-4 g.
  reg.add(spec_params(Law::Vdrc, c.g_micro), kSpectrumTag);
  reg.add(spec_params(Law::Vdrc, 1.0), kSpectrumTag);
  reg.add(spec_params(Law::Crc, c.g_micro), kSpectrumTag);
}

// Stage 2: law random drawing from the measured VDRC PDF of the same point (and seed).
void register_stage2(Study& st, Registry& reg2) {
  const Config& c = st.c;
  for (int n : {st.N, st.N2})
    for (double gm : c.gammas7)
      for (auto s : c.seeds) {
        const Params vp = point(c, Law::Vdrc, n, c.g_micro, gm, s);
        if (auto rp = random_from(st.get(vp), vp)) reg2.add(*rp);
      }
  const Params vp = st.spec_params(Law::Vdrc, c.g_micro);
  st.spec_rand = random_from(st.get(vp, kSpectrumTag), vp);
  if (st.spec_rand) reg2.add(*st.spec_rand, kSpectrumTag);
}

void fig3_fig4(Study& st) {
  const Config& c = st.c;
  Output& o = st.o;
  const int N = st.N;
  {
    struct Case {
      Law law;
      double g;
    };
    const std::vector<Case> cases{
        {Law::Crc, c.g_micro}, {Law::Vdrc, c.g_micro}, {Law::Crc, 1.0}, {Law::Vdrc, 1.0}};
    std::vector<Pdf> rp, vp;
    std::vector<const PointRecord*> used;
    std::vector<std::string> names;
    for (const auto& k : cases) {
      auto v = st.seeds_of(k.law, N, k.g, c.gamma_pdf);
      used.insert(used.end(), v.begin(), v.end());
      rp.push_back(mean_pdf(v, &PointRecord::pdf_r));
      vp.push_back(mean_pdf(v, &PointRecord::pdf_v));
      names.push_back(fmt::format("{}_{}", law_name(k.law), gname(k.g)));
    }
    const Params pp = point(c, Law::Vdrc, N, c.g_micro, c.gamma_pdf, 1);
    const double aw_micro = pp.a0_m() * pp.omega();
    const Params pg = point(c, Law::Vdrc, N, 1.0, c.gamma_pdf, 1);
    const double aw_g = pg.a0_m() * pg.omega();
    // fig 3 CSV: r bins (only the non-empty range of any curve).
    Csv f3;
    f3.cols = {"r_lo", "r_hi", "r"};
    for (const auto& n : names) f3.cols.push_back("pdf_" + n);
    std::size_t lo = SIZE_MAX, hi = 0;
    for (const auto& p : rp)
      for (std::size_t b = 0; b < p.density.size(); ++b)
        if (p.density[b] > 0) lo = std::min(lo, b), hi = std::max(hi, b);
    const Pdf* ref = nullptr;
    for (const auto& p : rp)
      if (!p.edges.empty()) ref = &p;
    std::vector<PlotDesc> plots3(1);
    plots3[0].title = fmt::format("Fig. 3: PDF of r, Γ = {}, N = {}", format_number(c.gamma_pdf), N);
    plots3[0].xlabel = "r";
    plots3[0].ylabel = "P(r)";
    plots3[0].logy = true;
    if (ref && lo <= hi) {
      lo = lo > 0 ? lo - 1 : lo;
      hi = std::min(hi + 1, ref->density.size() - 1);
      std::vector<double> xs;
      for (std::size_t b = lo; b <= hi; ++b) {
        std::vector<std::string> row{csv_number(ref->edges[b]), csv_number(ref->edges[b + 1]),
                                     csv_number(0.5 * (ref->edges[b] + ref->edges[b + 1]))};
        for (const auto& p : rp) row.push_back(p.density.size() > b ? csv_number(p.density[b]) : "");
        f3.rows.push_back(row);
        xs.push_back(0.5 * (ref->edges[b] + ref->edges[b + 1]));
      }
      for (std::size_t k = 0; k < rp.size(); ++k) {
        std::vector<double> ys;
        for (std::size_t b = lo; b <= hi; ++b)
          ys.push_back(rp[k].density.size() > b && rp[k].density[b] > 0 ? rp[k].density[b] : NAN);
        plots3[0].series.push_back(series(names[k], xs, ys, {}, "steps"));
      }
    }
    json res3;
    for (std::size_t k = 0; k < rp.size(); ++k) res3[names[k]] = {{"mean_r", rp[k].mean}, {"sd_r", rp[k].sd}};
    res3["tv_distance_crc_vdrc_at_g"] = total_variation(rp[2], rp[3]);
    res3["tv_distance_crc_vdrc_at_1e-4g"] = total_variation(rp[0], rp[1]);
    o.figure("fig3_r_pdf", "PDF of the restitution coefficient, CRC vs VDRC, 1e-4 g and g, Γ = 10",
             "claims 1, 2", {{"data.csv", f3}}, plots3, params_to_json(pp), hashes_of(used), wall_of(used),
             res3);

    // fig 4: v PDFs in units of A0ω.
    Csv f4;
    f4.cols = {"v_over_a0omega"};
    for (const auto& n : names) f4.cols.push_back("pdf_" + n);
    std::vector<PlotDesc> plots4(1);
    plots4[0].title = fmt::format("Fig. 4: PDF of v, Γ = {}, N = {}", format_number(c.gamma_pdf), N);
    plots4[0].xlabel = "v / (A0 ω)";
    plots4[0].ylabel = "P(v) A0 ω";
    std::size_t nb = 0;
    for (const auto& p : vp) nb = std::max(nb, p.density.size());
    std::vector<std::vector<double>> xs(vp.size()), ys(vp.size());
    json res4;
    for (std::size_t k = 0; k < vp.size(); ++k) {
      const double unit = cases[k].g == 1.0 ? aw_g : aw_micro;
      for (std::size_t b = 0; b < vp[k].density.size(); ++b) {
        xs[k].push_back(0.5 * (vp[k].edges[b] + vp[k].edges[b + 1]) / unit);
        ys[k].push_back(vp[k].density[b] * unit);
      }
      res4[names[k]] = moments(vp[k], unit);
      plots4[0].series.push_back(series(names[k], xs[k], ys[k], {}, "line"));
    }
    for (std::size_t b = 0; b < nb; ++b) {
      std::vector<std::string> row{xs[0].size() > b ? csv_number(xs[0][b]) : ""};
      for (std::size_t k = 0; k < vp.size(); ++k) row.push_back(ys[k].size() > b ? csv_number(ys[k][b]) : "");
      f4.rows.push_back(row);
    }
    res4["tv_distance_crc_vdrc_at_g"] = total_variation(vp[2], vp[3]);
    res4["tv_distance_crc_vdrc_at_1e-4g"] = total_variation(vp[0], vp[1]);
    res4["note"] = "v in units of A0ω of each g (the bins of all four curves coincide in these units)";
    o.figure("fig4_v_pdf", "PDF of rod velocities, CRC vs VDRC, 1e-4 g and g, Γ = 10", "claims 1, 3",
             {{"data.csv", f4}}, plots4, params_to_json(pp), hashes_of(used), wall_of(used), res4);
  }
}

// Figs. 5, 6 (+ Z̄) and the Bizon comparison: λ, τ_D f, Z̄ against Γ, one curve per (law, g).
void vs_gamma(Study& st, const std::vector<std::pair<Law, double>>& curves, const std::string& name,
              const std::string& title, const std::string& claim) {
  const Config& c = st.c;
  Output& o = st.o;
  const int N = st.N;
  Csv t;
  t.cols = {"law",      "g_scale", "gamma",       "lambda", "lambda_err",          "zbar",
            "zbar_err", "tau_d_f", "tau_d_f_err", "mean_r", "tc_elastic_fraction", "contact_time_fraction",
            "seeds",    "warnings"};
  std::vector<const PointRecord*> used;
  std::vector<PlotDesc> pl(3);
  Measured Observables::*const keys[] = {&Observables::lambda, &Observables::tau_d_f, &Observables::zbar};
  const char* labels[] = {"λ", "τ_D f", "Z̄"};
  for (int k = 0; k < 3; ++k) {
    pl[k].title = fmt::format("{}: {} against Γ, N = {}", title, labels[k], N);
    pl[k].xlabel = "Γ";
    pl[k].ylabel = labels[k];
    pl[k].logx = true;
    pl[k].logy = k == 1;
  }
  json res = json::object();
  for (const auto& [law, g] : curves) {
    std::vector<double> gx, y[3], e[3];
    std::vector<double> fit_x, fit_y, fit_e;
    for (double gm : c.gammas) {
      auto v = st.seeds_of(law, N, g, gm);
      used.insert(used.end(), v.begin(), v.end());
      SeedStat st[3];
      for (int k = 0; k < 3; ++k) st[k] = over_seeds(v, keys[k]);
      const SeedStat tcf = over_seeds(v, &Observables::tc_elastic_fraction),
                     ctf = over_seeds(v, &Observables::contact_time_fraction),
                     mr = over_seeds(v, &Observables::mean_r);
      std::size_t nw = 0;
      for (const PointRecord* j : v) nw += j->result.warnings.size();
      t.rows.push_back({std::string(law_name(law)), csv_number(g), csv_number(gm), csv_number(st[0].mean),
                        csv_number(st[0].err), csv_number(st[2].mean), csv_number(st[2].err),
                        csv_number(st[1].mean), csv_number(st[1].err), csv_number(mr.mean),
                        csv_number(tcf.mean), csv_number(ctf.mean), std::to_string(v.size()),
                        std::to_string(nw)});
      gx.push_back(gm);
      for (int k = 0; k < 3; ++k) y[k].push_back(st[k].mean), e[k].push_back(st[k].err);
      if (gm >= 5 && std::isfinite(st[1].mean)) {
        fit_x.push_back(gm);
        fit_y.push_back(st[1].mean);
        fit_e.push_back(st[1].err);
      }
    }
    const std::string cname = fmt::format("{}_{}", law_name(law), gname(g));
    for (int k = 0; k < 3; ++k) pl[k].series.push_back(series(cname, gx, y[k], e[k]));
    const an::LinearFit lf = an::fit_line(fit_x, fit_y, fit_e);
    const an::LinearFit pf = an::fit_power_law(fit_x, fit_y, fit_e);
    res[cname] = {{"gamma", gx},
                  {"lambda", y[0]},
                  {"lambda_err", e[0]},
                  {"tau_d_f", y[1]},
                  {"tau_d_f_err", e[1]},
                  {"zbar", y[2]},
                  {"zbar_err", e[2]},
                  {"tau_d_f_slope_gamma_ge_5", lf.slope},
                  {"tau_d_f_slope_err", lf.slope_err},
                  {"tau_d_f_power_exponent", pf.slope},
                  {"tau_d_f_power_exponent_err", pf.slope_err},
                  {"fit_chi2_per_dof", lf.dof > 0 ? lf.chi2 / lf.dof : NAN}};
  }
  o.figure(name, title, claim, {{"data.csv", t}}, pl, params_to_json(point(c, Law::Vdrc, N, 1e-4, 10, 1)),
           hashes_of(used), wall_of(used), res);
}

void fig5_fig6(Study& st) {
  const Config& c = st.c;

  std::vector<std::pair<Law, double>> curves;
  for (Law law : {Law::Vdrc, Law::Crc})
    for (double g : c.g_scales) curves.emplace_back(law, g);
  vs_gamma(st, curves, "fig5_6_vs_gamma", "Figs. 5, 6 (+ Z̄): λ, τ_D f, Z̄ against Γ for each g, VDRC and CRC",
           "claim 4");
}

void bizon_vs_vdrc(Study& st) {
  const Config& c = st.c;
  std::vector<std::pair<Law, double>> bc;
  for (double g : c.g_bizon) {
    bc.emplace_back(Law::Vdrc, g);
    bc.emplace_back(Law::Bizon, g);
  }
  vs_gamma(st, bc, "bizon_vs_vdrc", "Bizon law vs eq. 1 (VDRC): λ, τ_D f, Z̄ against Γ", "claim 7");
}

// Fig 7's three observables and their names in the CSV columns, plots and summary.
Measured Observables::*const kFig7Obs[] = {&Observables::lambda, &Observables::zbar, &Observables::tau_d_f};
const char* const kFig7Keys[] = {"lambda", "zbar", "tau_d_f"};

// The columns of fig 7's data.csv and crc_table.csv.
void fig7_columns(Csv& t, Csv& crc_table) {
  t.cols = {"n", "gamma"};
  for (const char* k : kFig7Keys)
    for (const char* kind : {"sim", "exp", "rand"})
      for (const char* suf : {"", "_err"}) t.cols.push_back(fmt::format("{}_{}{}", k, kind, suf));
  for (const char* k : {"exp_tail_mass", "exp_tail_share", "exp_above_grid_mass", "exp_below_grid_mass",
                        "lambda_exp_refinement_change", "lambda_exp_propagated_err",
                        "tc_elastic_fraction_sim", "contact_time_fraction_sim", "seeds"})
    t.cols.push_back(k);
  crc_table.cols = {"n",      "gamma",      "r",         "lambda_c",      "lambda_c_err",
                    "zbar_c", "zbar_c_err", "tau_d_f_c", "tau_d_f_c_err", "tc_elastic_fraction",
                    "seeds"};
}

// One Γ of fig 7 at N = n: its data row (sim, exp, rand ± error per observable, the λ_exp diagnostics) and
// the values plotted (y[k][q], e[k][q]: observable k, q = sim, exp, rand); the CRC table's rows at every r.
struct Fig7Point {
  std::vector<std::string> row;
  double y[3][3], e[3][3];
};
Fig7Point fig7_point(Study& st, int n, double gm, Csv& crc_table, std::vector<const PointRecord*>& used) {
  const Config& c = st.c;
  Fig7Point p;
  // CRC table at this Γ (mean over seeds at each node).
  std::vector<std::vector<double>> per_seed_exp(3), per_seed_rand(3);
  double tail_mass = 0, tail_share = 0, above = 0, below = 0, refine = 0, prop_err = 0;
  int npdf = 0;
  an::Table1D tab[3];
  for (double r : c.crc_grid) {
    auto v = st.seeds_of(Law::Crc, n, c.g_micro, gm, r);
    used.insert(used.end(), v.begin(), v.end());
    SeedStat st[3];
    for (int k = 0; k < 3; ++k) st[k] = over_seeds(v, kFig7Obs[k]);
    const SeedStat tcf = over_seeds(v, &Observables::tc_elastic_fraction);
    crc_table.rows.push_back({std::to_string(n), csv_number(gm), csv_number(r), csv_number(st[0].mean),
                              csv_number(st[0].err), csv_number(st[1].mean), csv_number(st[1].err),
                              csv_number(st[2].mean), csv_number(st[2].err), csv_number(tcf.mean),
                              std::to_string(v.size())});
    for (int k = 0; k < 3; ++k)
      if (std::isfinite(st[k].mean)) {
        tab[k].x.push_back(r);
        tab[k].y.push_back(st[k].mean);
        tab[k].yerr.push_back(std::isfinite(st[k].err) ? st[k].err : 0.0);
      }
  }
  // Per seed: λ_exp from that seed's VDRC PDF and that seed's CRC runs; λ_rand from that
  // seed's random run.
  std::vector<const PointRecord*> sims;
  for (auto s : c.seeds) {
    const Params vp = point(c, Law::Vdrc, n, c.g_micro, gm, s);
    const PointRecord* vd = st.get(vp);
    if (!vd) continue;
    sims.push_back(vd);
    const HistView h = vd->pdf_r.value_or(HistView{});
    std::vector<double> edges, dens = h.density;
    for (int b = 0; b <= h.bins; ++b) edges.push_back(h.edge(b));
    for (int k = 0; k < 3; ++k) {
      an::Table1D ts;
      for (double r : c.crc_grid) {
        const PointRecord* cr = st.get(point(c, Law::Crc, n, c.g_micro, gm, s, r));
        const double y = cr ? (cr->result.*kFig7Obs[k]).value : NAN;
        if (std::isfinite(y)) ts.x.push_back(r), ts.y.push_back(y);
      }
      if (ts.x.size() >= 2 && h.total > 0)
        per_seed_exp[k].push_back(an::integrate_against_pdf(ts, edges, dens, 0.99).value);
    }
    if (auto rp = random_from(vd, vp))
      if (const PointRecord* rr = st.get(*rp)) {
        used.push_back(rr);
        for (int k = 0; k < 3; ++k) per_seed_rand[k].push_back((rr->result.*kFig7Obs[k]).value);
      }
    // Diagnostics of the seed-averaged λ_exp: tail, grid coverage, refinement, propagated error.
    if (tab[0].x.size() >= 3 && h.total > 0) {
      const auto e = an::integrate_against_pdf(tab[0], edges, dens, 0.99);
      const auto ec = an::integrate_against_pdf(an::coarsened(tab[0]), edges, dens, 0.99);
      tail_mass += e.tail_mass;
      tail_share += e.value != 0 ? e.tail_contribution / e.value : 0;
      above += e.above_mass;
      below += e.below_mass;
      refine += e.value - ec.value;
      prop_err += e.error;
      ++npdf;
    }
  }
  used.insert(used.end(), sims.begin(), sims.end());
  if (npdf)
    tail_mass /= npdf, tail_share /= npdf, above /= npdf, below /= npdf, refine /= npdf, prop_err /= npdf;
  std::vector<std::string>& row = p.row;
  row = {std::to_string(n), csv_number(gm)};
  for (int k = 0; k < 3; ++k) {
    const SeedStat sim = over_seeds(sims, kFig7Obs[k]);
    const SeedStat ex = over_values(per_seed_exp[k]);
    const SeedStat ra = over_values(per_seed_rand[k]);
    for (const SeedStat* st : {&sim, &ex, &ra})
      row.push_back(csv_number(st->mean)), row.push_back(csv_number(st->err));
    p.y[k][0] = sim.mean, p.e[k][0] = sim.err;
    p.y[k][1] = ex.mean, p.e[k][1] = ex.err;
    p.y[k][2] = ra.mean, p.e[k][2] = ra.err;
  }
  const SeedStat tcf = over_seeds(sims, &Observables::tc_elastic_fraction),
                 ctf = over_seeds(sims, &Observables::contact_time_fraction);
  for (double x : {tail_mass, tail_share, above, below, refine, prop_err, tcf.mean, ctf.mean})
    row.push_back(csv_number(npdf || std::isfinite(x) ? x : NAN));
  row.push_back(std::to_string(sims.size()));
  return p;
}

// Fig 7's plots at N = n (one per observable: sim, exp, rand against Γ) and their summary numbers.
json fig7_plots(int n, const std::vector<double>& gx, const std::vector<double> (&ys)[3][3],
                const std::vector<double> (&es)[3][3], std::vector<PlotDesc>& pl) {
  json rn = json::object();
  rn["gamma"] = gx;
  for (int k = 0; k < 3; ++k) {
    PlotDesc pd;
    pd.title = fmt::format("Fig. 7: {}_sim, {}_exp, {}_rand against Γ, N = {}, 1e-4 g", kFig7Keys[k],
                           kFig7Keys[k], kFig7Keys[k], n);
    pd.xlabel = "Γ";
    pd.ylabel = kFig7Keys[k];
    pd.logx = true;
    const char* kinds[] = {"sim", "exp", "rand"};
    for (int q = 0; q < 3; ++q) {
      pd.series.push_back(series(fmt::format("{}_{}", kFig7Keys[k], kinds[q]), gx, ys[k][q], es[k][q],
                                 q == 0 ? "linemarkers" : "markers"));
      rn[fmt::format("{}_{}", kFig7Keys[k], kinds[q])] = ys[k][q];
      rn[fmt::format("{}_{}_err", kFig7Keys[k], kinds[q])] = es[k][q];
    }
    pl.push_back(pd);
  }
  return rn;
}

void fig7(Study& st) {
  const Config& c = st.c;
  const int N = st.N;
  Csv t, crc_table;
  fig7_columns(t, crc_table);
  std::vector<const PointRecord*> used;
  std::vector<PlotDesc> pl;
  json res = json::object();
  for (int n : {N, st.N2}) {
    std::vector<double> gx, ys[3][3], es[3][3];
    for (double gm : c.gammas7) {
      const Fig7Point p = fig7_point(st, n, gm, crc_table, used);
      for (int k = 0; k < 3; ++k)
        for (int q = 0; q < 3; ++q) ys[k][q].push_back(p.y[k][q]), es[k][q].push_back(p.e[k][q]);
      t.rows.push_back(p.row);
      gx.push_back(gm);
    }
    res[fmt::format("n{}", n)] = fig7_plots(n, gx, ys, es, pl);
  }
  st.o.figure("fig7_sim_exp_rand",
              "λ_sim, λ_exp (eq. 2), λ_rand (and Z̄, τ_D f) against Γ at 1e-4 g, N = 10 and 30", "claim 5",
              {{"data.csv", t}, {"crc_table.csv", crc_table}}, pl,
              params_to_json(point(c, Law::Vdrc, N, c.g_micro, 10, 1)), hashes_of(used), wall_of(used), res);
}

// A spectrum's key numbers for summary.json.
json spectrum_summary(const SpectrumRecord& s) {
  return {{"n", s.n},
          {"collisions_per_cycle", s.collisions_per_cycle},
          {"peak_to_median", s.peak_to_median},
          {"constant", s.constant},
          {"top_peak", s.peaks.empty() ? json() : s.peaks[0].to_json()},
          {"variance", s.variance},
          {"low_freq_exponent", s.low_freq_exponent},
          {"low_freq_exponent_err", s.low_freq_exponent_err},
          {"integrated_correlation_collisions", s.integrated_correlation_collisions}};
}

void fig8(Study& st) {
  const Config& c = st.c;
  Output& o = st.o;
  {
    std::vector<std::pair<std::string, const PointRecord*>> sp{
        {"vdrc_1e-4g", st.get(st.spec_params(Law::Vdrc, c.g_micro), kSpectrumTag)},
        {"vdrc_g", st.get(st.spec_params(Law::Vdrc, 1.0), kSpectrumTag)},
        {"crc_1e-4g", st.get(st.spec_params(Law::Crc, c.g_micro), kSpectrumTag)}};
    if (st.spec_rand) {
      const PointRecord* j = st.get(*st.spec_rand, kSpectrumTag);
      sp.emplace_back("random_1e-4g", j);
    }
    Csv spec, acf, peaks;
    spec.cols = {"curve", "freq_per_collision", "period_collisions", "psd"};
    acf.cols = {"lag_collisions"};
    peaks.cols = {"curve", "rank", "period_collisions", "period_cycles", "freq_per_collision", "prominence"};
    std::vector<PlotDesc> pl(2);
    pl[0].title = "Fig. 8: power spectrum of the r sequence, Γ = 10, N = 10";
    pl[0].xlabel = "frequency (1/collisions)";
    pl[0].ylabel = "PSD";
    pl[0].logx = pl[0].logy = true;
    pl[1].title = "Autocorrelation C(k) of the r sequence, Γ = 10, N = 10";
    pl[1].xlabel = "k (collisions)";
    pl[1].ylabel = "C(k)";
    json res = json::object();
    std::vector<const PointRecord*> used;
    std::size_t maxlag = 0;
    for (const auto& [name, j] : sp)
      if (j && j->spectrum) maxlag = std::max(maxlag, j->spectrum->acf.size());
    std::vector<std::vector<double>> acfs;
    for (const auto& [name, j] : sp) {
      acf.cols.push_back("C_" + name);
      std::vector<double> a;
      if (!j || !j->spectrum) {
        acfs.push_back(a);
        continue;
      }
      used.push_back(j);
      const SpectrumRecord& s = *j->spectrum;
      const std::vector<double>&f = s.freq, &p = s.power;
      a = s.acf;
      for (std::size_t i = 0; i < f.size(); ++i)
        spec.rows.push_back({name, csv_number(f[i]), csv_number(1 / f[i]), csv_number(p[i])});
      int rank = 0;
      for (const SpectrumPeak& pk : s.peaks)
        peaks.rows.push_back({name, std::to_string(++rank), csv_number(pk.period_collisions),
                              csv_number(pk.period_cycles), csv_number(pk.freq), csv_number(pk.prominence)});
      pl[0].series.push_back(series(name, f, p, {}, "line"));
      std::vector<double> lags;
      const std::size_t shown = std::min<std::size_t>(a.size(), 400);
      for (std::size_t k = 0; k < shown; ++k) lags.push_back(static_cast<double>(k));
      pl[1].series.push_back(
          series(name, lags, std::vector<double>(a.begin(), a.begin() + shown), {}, "line"));
      res[name] = spectrum_summary(s);
      acfs.push_back(a);
    }
    for (std::size_t k = 0; k < maxlag; ++k) {
      std::vector<std::string> row{std::to_string(k)};
      for (const auto& a : acfs) row.push_back(a.size() > k ? csv_number(a[k]) : "");
      acf.rows.push_back(row);
    }
    o.figure("fig8_spectrum", "Power spectrum and autocorrelation of the sequence of r (VDRC, CRC, random)",
             "claim 6", {{"spectrum.csv", spec}, {"acf.csv", acf}, {"peaks.csv", peaks}}, pl,
             params_to_json(st.spec_params(Law::Vdrc, c.g_micro)), hashes_of(used), wall_of(used), res);
  }
}

// The paper's figures in the order they are built; `section` names the figure in an error message.
struct FigureSpec {
  const char* section;
  void (*make)(Study&);
};
constexpr FigureSpec kFigures[] = {
    {"fig 3 and fig 4", fig3_fig4},
    {"figs 5, 6 (+ Z̄)", fig5_fig6},
    {"the Bizon comparison", bizon_vs_vdrc},
    {"fig 7", fig7},
    {"fig 8", fig8},
};

// Stage 1 and 2 outcomes, for the summary.
struct Stages {
  std::size_t runs = 0, computed = 0, reused = 0;
  std::uint64_t collisions = 0;
  std::vector<std::string> errors;
  void add(const SweepOutcome& s, std::size_t points) {
    runs += points;
    computed += s.computed;
    reused += s.reused;
    collisions += s.collisions;
    errors.insert(errors.end(), s.errors.begin(), s.errors.end());
  }
};

void write_summary(const Output& o, const Stages& all, double wall, int jobs, bool quiet) {
  io::write_atomic(o.dir / "plots.json", o.plots.dump(1) + "\n");
  json summary;
  summary["version"] = MICROBED_VERSION;
  summary["statistics"] = o.common;
  summary["wall_s"] = wall;
  summary["runs"] = all.runs;
  summary["runs_computed"] = all.computed;
  summary["runs_reused"] = all.reused;
  summary["collisions_computed"] = all.collisions;
  summary["jobs"] = jobs > 0 ? jobs : static_cast<int>(std::thread::hardware_concurrency());
  summary["errors"] = all.errors;
  summary["pngs_written"] = static_cast<bool>(o.plot) && o.png_failures.empty();
  summary["png_failures"] = o.png_failures;
  summary["figures"] = o.summary;
  io::write_atomic(o.dir / "summary.json", summary.dump(2) + "\n");
  if (!quiet) {
    std::fprintf(stderr, "figures: %zu runs (%zu computed, %zu cached) in %.1f s -> %s\n", all.runs,
                 all.computed, all.reused, wall, o.dir.c_str());
    if (!o.plot)
      std::fprintf(stderr,
                   "figures: PNG plots NOT produced (this executable has no renderer hook); plot data is in "
                   "%s/plots.json and each figure's CSV\n",
                   o.dir.c_str());
    for (const auto& f : o.png_failures) std::fprintf(stderr, "figures: PNG failed: %s\n", f.c_str());
  }
  for (const auto& e : all.errors) std::fprintf(stderr, "microbed figures: run failed: %s\n", e.c_str());
}

// Stores a sweep's records by hash, read into PointRecords (the one place figures reads record JSON).
void keep(std::map<std::string, PointRecord>& rec, const SweepOutcome& s) {
  for (const json& r : s.records) {
    PointRecord p = PointRecord::from_json(r);
    const std::string h = p.hash;
    rec[h] = std::move(p);
  }
}

bool interrupted(const SweepOutcome& s) {
  if (s.interrupted)
    std::fprintf(stderr, "microbed figures: interrupted; rerun the same command to resume\n");
  return s.interrupted;
}

}  // namespace

namespace {

// The parameters common to every figure, for summary.json.
json common_of(const Config& c, bool quick) {
  return {{"quick", quick},
          {"cycles", c.cycles},
          {"warmup_collisions_per_rod", c.warmup},
          {"samples_per_cycle", 10},
          {"seeds", c.seeds},
          {"r_bins", c.r_bins},
          {"spectrum_cycles", c.spectrum_cycles},
          {"max_wall_s_per_run", c.max_wall_s},
          {"tc_s_at_1e-4_g", Params{}.tc_s()},
          {"tc_rule", std::string(tc_rule_name(Params{}.tc_rule))},
          {"eps", 0.92},
          {"a0_d", 1.0},
          {"fig7_gammas", c.gammas7}};
}

// Runs one stage's points (cached), keeping the records; false when interrupted.
bool run_stage(const Registry& reg, SweepOptions& so, const char* label,
               std::map<std::string, PointRecord>& rec, Stages& all) {
  so.label = label;
  SweepOutcome s = run_sweep(reg.points, so);
  all.add(s, reg.points.size());
  keep(rec, s);
  return !interrupted(s);
}

// Every figure once the runs are cached; the exit status.
int figures_body(const FiguresOptions& fo, const Plotters& plotters, std::string& section) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  if (fo.jobs < 0) throw cli::UsageError(fmt::format("--jobs {}: must be >= 0 (0 = all cores)", fo.jobs));
  Config c = make_config(fo.quick);
  if (fo.gammas7) c.gammas7 = *fo.gammas7;
  Output o;
  o.dir = fo.out;
  o.plot = plotters.plot;
  cli::usable_out_dir("--out", fo.out);
  o.common = common_of(c, fo.quick);
  SweepOptions so;
  so.jobs = fo.jobs;
  so.out = o.dir / "cache";
  so.index_in_name = false;
  so.quiet = fo.quiet;
  so.runner = runner;
  std::map<std::string, PointRecord> rec;
  Stages all;

  // ---- Stage 1: every run that does not need another run's output.
  section = "Stage 1";
  Registry reg;
  register_stage1(c, reg);
  if (!fo.quiet)
    std::fprintf(stderr, "figures: stage 1, %zu runs (%s statistics)\n", reg.points.size(),
                 fo.quick ? "quick" : "full");
  if (!run_stage(reg, so, "figures (stage 1)", rec, all)) return 130;
  Study st(c, o, rec);

  // ---- Stage 2: law random drawing from the measured VDRC PDF of the same point (and seed).
  section = "Stage 2";
  Registry reg2;
  register_stage2(st, reg2);
  if (!fo.quiet) std::fprintf(stderr, "figures: stage 2, %zu runs of law random\n", reg2.points.size());
  if (!run_stage(reg2, so, "figures (stage 2)", rec, all)) return 130;

  for (const FigureSpec& f : kFigures) {
    section = f.section;
    f.make(st);
  }

  // ---- fig 9, beyond the paper: the (Γ, g) phase map (map.hpp), through the same cache.
  section = "fig 9";
  json map_results;
  const SweepOutcome s3 =
      run_map_figure(o.dir / "fig9_map", so.out, fo.quick, fo.jobs, fo.quiet, plotters.heatmap, map_results);
  all.add(s3, s3.records.size());
  if (interrupted(s3)) return 130;
  o.summary["fig9_map"] = map_results;

  section = "Top-level files.";
  write_summary(o, all, std::chrono::duration<double>(clock::now() - t0).count(), fo.jobs, fo.quiet);
  return all.errors.empty() ? 0 : 1;
}

}  // namespace

int run_figures(const FiguresOptions& fo, const Plotters& plotters) {
  std::string section = "setup";
  try {
    return figures_body(fo, plotters, section);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("while building {}: {}", section, e.what()));
  }
}

}  // namespace microbed::study
