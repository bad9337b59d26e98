#include "microbed/tui/compare_screen.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "microbed/law_table.hpp"
#include "microbed/tui/screen.hpp"

namespace microbed::tui {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string pm(bool utf8) {
  return utf8 ? "±" : "+-";
}
std::string val_err(double v, double e, bool utf8) {
  if (!std::isfinite(v)) return "-";
  std::string s = fmt_num(v, 4);
  if (std::isfinite(e)) s += pm(utf8) + fmt_num(e, 2);
  return s;
}
// The running value of an observable of a column: the last series point (NaN before the first sample).
double last_value(const ColumnFrame& c, Observable w) {
  return c.series.empty() ? kNaN : observable_value(c.series.back(), w);
}
double last_error(const ColumnFrame& c, Observable w) {
  return c.series.empty() ? kNaN : observable_error(c.series.back(), w);
}
}  // namespace

// The law table's TermColour is numbered as Color.
static_assert(static_cast<int>(TermColour::Red) == static_cast<int>(Color::Red) &&
              static_cast<int>(TermColour::White) == static_cast<int>(Color::White));
Color law_colour(Law law) {
  return static_cast<Color>(law_entry(law).term_colour);
}

Ratio ratio_of(double a, double ea, double b, double eb) {
  Ratio r;
  if (!std::isfinite(a) || !std::isfinite(b) || b == 0) {
    r.value = r.err = kNaN;
    return r;
  }
  r.value = a / b;
  const double ra = a != 0 && std::isfinite(ea) ? ea / a : 0, rb = std::isfinite(eb) ? eb / b : 0;
  r.err = std::fabs(r.value) * std::sqrt(ra * ra + rb * rb);
  return r;
}

CompareLayout compare_layout(int rows, int cols, int k) {
  CompareLayout L;
  L.rows = std::max(rows, 0);
  L.cols = std::max(cols, 0);
  L.k = std::clamp(k, 1, 4);
  const int compact_rows = 2 + 3 * L.k;
  L.need_rows = compact_rows;
  L.need_cols = kCompareMinCols;
  if (L.rows < compact_rows || L.cols < kCompareMinCols) {
    L.too_small = true;
    return L;
  }
  L.status = Rect{0, 0, 1, L.cols};
  L.message = Rect{L.rows - 1, 0, 1, L.cols};
  const int hw = std::min(L.cols, 80), hh = std::min(L.rows, 30);
  L.help = Rect{(L.rows - hh) / 2, (L.cols - hw) / 2, hh, hw};
  const int body_y = 1, body_h = L.rows - 2;
  if (L.rows < compare_full_rows(L.k) || L.cols < kCompareFullCols) {
    L.compact = true;
    const int each = body_h / L.k;
    for (int i = 0; i < L.k; ++i) {
      const int h = i + 1 < L.k ? each : body_h - each * (L.k - 1);
      L.block.push_back(Rect{body_y + i * each, 0, h, L.cols});
    }
    return L;
  }
  // Full: the column panels on the left, each 10-16 cells wide.
  const int cw = std::clamp(L.cols / (3 * L.k), 10, 16);
  for (int i = 0; i < L.k; ++i) L.column.push_back(Rect{body_y, i * cw, body_h, cw});
  const int rx = L.k * cw, rw = L.cols - rx;
  const int table_h = L.k + 3;
  const int hist_h = std::max(7, body_h / 4);
  int st_h = std::max(3 * L.k + 2, body_h * 2 / 5);
  int plot_h = body_h - st_h - table_h - hist_h;
  if (plot_h < 6) {
    st_h -= 6 - plot_h;
    plot_h = 6;
  }
  L.spacetime = Rect{body_y, rx, st_h, rw};
  L.table = Rect{body_y + st_h, rx, table_h, rw};
  L.plot = Rect{body_y + st_h + table_h, rx, plot_h, rw};
  const int hy = body_y + st_h + table_h + plot_h;
  L.hist_v = Rect{hy, rx, hist_h, rw / 2};
  L.hist_r = Rect{hy, rx + rw / 2, hist_h, rw - rw / 2};
  return L;
}

Grid draw_compare_table(const std::vector<ColumnFrame>& cols, int selected, int h, int w, const Style& st) {
  Grid g(std::max(h, 0), std::max(w, 0));
  if (h < 2 || w < 20 || cols.empty()) return g;
  const bool u = st.utf8;
  // Columns: law | λ | Z̄ | τ_D f | λ/λ₁ | Z̄/Z̄₁ | τ/τ₁ (the ratios when wide enough).
  const int lw = 13;
  const bool ratios = w >= lw + 3 * 15 + 3 * 15;
  const int vw = ratios ? 15 : std::max(10, (w - lw) / 3);
  const std::string first = cols.front().label;
  int x = lw;
  g.put(0, 0, "law");
  for (Observable o : kPlottedObservables) {
    g.put(0, x, observable_name(o, u), Color::Default, true);
    x += vw;
  }
  if (ratios)
    for (Observable o : kPlottedObservables) {
      g.put(0, x, observable_name(o, u) + "/" + first, Color::Default, true);
      x += 15;
    }
  for (std::size_t i = 0; i < cols.size() && static_cast<int>(i) + 1 < h; ++i) {
    const ColumnFrame& c = cols[i];
    const int y = static_cast<int>(i) + 1;
    const Color lc = law_colour(c.snap.params.law);
    g.put(y, 0, (static_cast<int>(i) == selected ? (u ? "▶" : ">") : " ") + c.label, lc, true);
    if (c.waiting) {
      g.put(y, lw, c.note, Color::Default);
      continue;
    }
    x = lw;
    for (Observable o : kPlottedObservables) {
      g.put(y, x, val_err(last_value(c, o), last_error(c, o), u));
      x += vw;
    }
    if (ratios && i > 0)
      for (Observable o : kPlottedObservables) {
        const Ratio r = ratio_of(last_value(c, o), last_error(c, o), last_value(cols.front(), o),
                                 last_error(cols.front(), o));
        g.put(y, x, val_err(r.value, r.err, u), lc);
        x += 15;
      }
  }
  return g;
}

Grid draw_series_overlay(const std::vector<ColumnFrame>& cols, Observable which, int h, int w,
                         const Style& st) {
  Grid g(std::max(h, 0), std::max(w, 0));
  if (h < 1 || w < 12) return g;
  // Header: the name, then each law's current value in its colour.
  int x = g.put(0, 0, observable_name(which, st.utf8) + ":", Color::Default, true) + 1;
  for (const ColumnFrame& c : cols) {
    if (c.waiting) continue;
    x += g.put(0, x, c.label + " " + val_err(last_value(c, which), last_error(c, which), st.utf8),
               law_colour(c.snap.params.law)) +
         2;
  }
  if (h < 3) return g;
  std::vector<SeriesLine> lines;
  for (const ColumnFrame& c : cols) lines.push_back(SeriesLine{&c.series, law_colour(c.snap.params.law)});
  g.blit(1, 0, draw_series_plot(lines, which, h - 1, w, st));
  return g;
}

Grid draw_histogram_overlay(const std::vector<const Histogram*>& hs, const std::vector<Color>& colours,
                            const std::vector<std::string>& names, int h, int w, const Style& st, double lo,
                            double hi) {
  Grid g(std::max(h, 0), std::max(w, 0));
  if (h < 3 || w < 12 || !(hi > lo)) return g;
  // Legend on row 0, range on the last row, curves between.
  int x = 0;
  for (std::size_t i = 0; i < hs.size(); ++i)
    x += g.put(0, x, (st.utf8 ? "━ " : "- ") + names[i], colours[i]) + 2;
  g.put(h - 1, 0, fmt_num(lo));
  const std::string hs_ = fmt_num(hi);
  g.put(h - 1, w - display_width(hs_), hs_);
  DotCanvas cv(h - 2, w, st.utf8);
  const int W = cv.width_px(), H = cv.height_px();
  std::vector<std::vector<double>> dens(hs.size(), std::vector<double>(static_cast<std::size_t>(W), 0.0));
  double peak = 0;
  for (std::size_t i = 0; i < hs.size(); ++i) {
    dens[i] = density_columns(*hs[i], lo, hi, W);
    for (double d : dens[i]) peak = std::max(peak, d);
  }
  if (peak <= 0) {
    g.put(h / 2, std::max(0, (w - 9) / 2), "(no data)");
    return g;
  }
  for (std::size_t i = 0; i < hs.size(); ++i) {
    int lpy = -1;
    for (int px = 0; px < W; ++px) {
      const double d = dens[i][static_cast<std::size_t>(px)];
      const int py = H - 1 - static_cast<int>(std::lround(d / peak * (H - 1)));
      // Join vertical jumps so a curve stays connected.
      if (lpy >= 0)
        for (int y = std::min(lpy, py); y <= std::max(lpy, py); ++y)
          cv.dot(px, y, colours[i], static_cast<int>(i), '*');
      else
        cv.dot(px, py, colours[i], static_cast<int>(i), '*');
      lpy = py;
    }
  }
  g.blit(1, 0, cv.grid());
  const std::string pk = "peak " + fmt_num(peak);
  g.put(0, std::max(x, w - display_width(pk)), pk);
  return g;
}

std::string compare_status_text(const Frame& f, bool utf8, int width) {
  const Params& p = f.snap.params;
  char buf[96];
  std::vector<StatusPart> parts;
  parts.push_back({"compare", "cmp", 9});
  parts.push_back({"N=" + std::to_string(p.n), "N=" + std::to_string(p.n), 8});
  std::snprintf(buf, sizeof buf, utf8 ? "Γ=%.2f" : "G=%.2f", p.gamma);
  parts.push_back({buf, (utf8 ? "Γ=" : "G=") + fmt_num(p.gamma), 6});
  parts.push_back({"g=" + g_label(p.g_scale) + " g0", "g=" + g_label(p.g_scale), 7});
  std::snprintf(buf, sizeof buf, "t=%.1f cyc", f.snap.t_cycles);
  parts.push_back({buf, buf, 1});
  for (const ColumnFrame& c : f.cols) {
    const std::string rate = c.waiting ? std::string("waiting") : fmt_count(c.coll_per_s) + "/s";
    parts.push_back({c.label + " " + rate, c.label + " " + rate, 3});
  }
  std::string state = status_state(f, utf8), state_brief = state;
  if (f.error.empty() && !f.paused) {
    state_brief = "RUNNING";
    if (f.recording) state_brief += std::string(utf8 ? " ● REC " : " * REC ") + std::to_string(f.rec_frames);
  }
  parts.push_back({state, state_brief, 0});
  return fit_status(parts, width, utf8);
}

namespace {

// The height range every column panel and strip shares: the highest rod of any law.
double shared_top(const Frame& f, const ScreenState& s) {
  double top = s.scale == HeightScale::Follow ? s.follow_top : s.max_top;
  for (const ColumnFrame& c : f.cols)
    for (double z : c.snap.z) top = std::max(top, z);
  return top;
}

// Compact: one block per law, its numbers on the first line, a mini space-time strip below.
void draw_compact(Grid& g, const CompareLayout& L, const Frame& f, const ScreenState& s, const Style& st) {
  const int k = static_cast<int>(f.cols.size());
  const Params& p = f.snap.params;
  (void)k, (void)p, (void)s;
  // One block per law: its numbers on the first line, a mini space-time strip below.
  double trace_top = p.a0_m();
  for (const ColumnFrame& c : f.cols)
    for (const TraceSample& ts : c.trace)
      for (double z : ts.z) trace_top = std::max(trace_top, z);
  const HeightMap hm =
      height_map(p, s.scale == HeightScale::Log ? HeightScale::Log : HeightScale::Fixed, trace_top);
  for (int i = 0; i < k; ++i) {
    const ColumnFrame& c = f.cols[static_cast<std::size_t>(i)];
    const Rect& r = L.block[static_cast<std::size_t>(i)];
    const Color lc = law_colour(c.snap.params.law);
    int x = g.put(r.y, 0, (i == f.selected ? (st.utf8 ? "▶" : ">") : " ") + c.label, lc, true) + 1;
    if (c.waiting) {
      g.put(r.y, x + 1, c.note);
      continue;
    }
    std::string nums;
    for (Observable o : kPlottedObservables)
      nums += "  " + observable_name(o, st.utf8) + " " + val_err(last_value(c, o), last_error(c, o), st.utf8);
    if (i > 0) {
      const Ratio q = ratio_of(last_value(c, Observable::Lambda), last_error(c, Observable::Lambda),
                               last_value(f.cols.front(), Observable::Lambda),
                               last_error(f.cols.front(), Observable::Lambda));
      nums += "  " + observable_name(Observable::Lambda, st.utf8) + "/" + f.cols.front().label + " " +
              val_err(q.value, q.err, st.utf8);
    }
    g.put(r.y, x, nums);
    if (r.h > 1) g.blit(r.y + 1, 0, draw_spacetime(c.trace, hm, r.h - 1, r.w, st, lc));
  }
}

// Full: the column panels, one height scale for all.
void draw_columns(Grid& g, const CompareLayout& L, const Frame& f, const ScreenState& s, const Style& st) {
  const int k = static_cast<int>(f.cols.size());
  const Params& p = f.snap.params;
  (void)k, (void)p, (void)s;
  const double top = shared_top(f, s);
  // Column panels, one height scale for all.
  const HeightMap hm = height_map(p, s.scale, top);
  for (int i = 0; i < k; ++i) {
    const ColumnFrame& c = f.cols[static_cast<std::size_t>(i)];
    const Rect& r = L.column[static_cast<std::size_t>(i)];
    const Color lc = law_colour(c.snap.params.law);
    draw_box(g, r.y, r.x, r.h, r.w, (i == f.selected ? (st.utf8 ? "▶" : ">") : "") + c.label, st.utf8, lc);
    if (c.waiting) {
      g.put(r.y + 2, r.x + 1, "waiting");
      g.put(r.y + 3, r.x + 1, "for VDRC");
      g.put(r.y + 4, r.x + 1, "P(r)");
      continue;
    }
    g.blit(r.y + 1, r.x + 1, draw_column(c.snap, hm, r.h - 2, r.w - 2, st));
  }
}

void draw_strips(Grid& g, const CompareLayout& L, const Frame& f, const ScreenState& s, const Style& st) {
  const int k = static_cast<int>(f.cols.size());
  const Params& p = f.snap.params;
  (void)k, (void)p, (void)s;
  // Space-time strips, stacked, one height range.
  {
    const Rect& r = L.spacetime;
    const int px = (r.w - 2) * (st.utf8 ? 2 : 1);
    double ttop = p.a0_m();
    double span = 0;
    for (const ColumnFrame& c : f.cols) {
      const std::size_t n = c.trace.size(),
                        k0 = n > static_cast<std::size_t>(px) ? n - static_cast<std::size_t>(px) : 0;
      for (std::size_t j = k0; j < n; ++j)
        for (double z : c.trace[j].z) ttop = std::max(ttop, z);
      if (n > k0) span = std::max(span, c.trace.back().t_cycles - c.trace[k0].t_cycles);
    }
    const HeightMap sm =
        height_map(p, s.scale == HeightScale::Log ? HeightScale::Log : HeightScale::Fixed, ttop);
    char title[96];
    std::snprintf(title, sizeof title, "space-time per law: heights 0..%.0f d, last %.1f cycles", sm.hi / kD,
                  span);
    draw_box(g, r.y, r.x, r.h, r.w, title, st.utf8);
    const int inner = r.h - 2, each = inner / k;
    for (int i = 0; i < k; ++i) {
      const ColumnFrame& c = f.cols[static_cast<std::size_t>(i)];
      const int y = r.y + 1 + i * each, h = i + 1 < k ? each : inner - each * (k - 1);
      const Color lc = law_colour(c.snap.params.law);
      g.blit(y, r.x + 1, draw_spacetime(c.trace, sm, h, r.w - 2, st, lc));
      g.put(y, r.x + 1, c.label, lc, true);
    }
  }
}

void draw_table(Grid& g, const CompareLayout& L, const Frame& f, const ScreenState& s, const Style& st) {
  const int k = static_cast<int>(f.cols.size());
  const Params& p = f.snap.params;
  (void)k, (void)p, (void)s;
  {
    const Rect& r = L.table;
    char title[96];
    std::snprintf(title, sizeof title, "observables since t=%.1f cyc, ratios to %s", f.stats_since_cycles,
                  f.cols.front().label.c_str());
    draw_box(g, r.y, r.x, r.h, r.w, title, st.utf8);
    g.blit(r.y + 1, r.x + 1, draw_compare_table(f.cols, f.selected, r.h - 2, r.w - 2, st));
  }
}

void draw_plots(Grid& g, const CompareLayout& L, const Frame& f, const ScreenState& s, const Style& st) {
  const int k = static_cast<int>(f.cols.size());
  const Params& p = f.snap.params;
  (void)k, (void)p, (void)s;
  {
    const Rect& r = L.plot;
    draw_box(g, r.y, r.x, r.h, r.w, "running values, overlaid", st.utf8);
    const int ih = r.h - 2, iw = r.w - 2;
    if (ih >= 9) {
      const int each = ih / 3;
      for (int j = 0; j < 3; ++j)
        g.blit(r.y + 1 + j * each, r.x + 1,
               draw_series_overlay(f.cols, kPlottedObservables[j], j < 2 ? each : ih - 2 * each, iw, st));
    } else {
      g.blit(r.y + 1, r.x + 1, draw_series_overlay(f.cols, Observable::Lambda, ih, iw, st));
    }
  }
}

void draw_pdfs(Grid& g, const CompareLayout& L, const Frame& f, const ScreenState& s, const Style& st) {
  const int k = static_cast<int>(f.cols.size());
  const Params& p = f.snap.params;
  (void)k, (void)p, (void)s;
  {
    std::vector<const Histogram*> hv, hr;
    std::vector<Color> colours;
    std::vector<std::string> names;
    double vlo = 0, vhi = 0, rlo = 1, rhi = 1;
    for (const ColumnFrame& c : f.cols) {
      if (c.waiting) continue;
      hv.push_back(&c.snap.v_hist);
      hr.push_back(&c.snap.r_hist);
      colours.push_back(law_colour(c.snap.params.law));
      names.push_back(c.label);
      double a = 0, b = 0;
      v_view_range(c.snap.v_hist, a, b);
      vlo = std::min(vlo, a);
      vhi = std::max(vhi, b);
      r_view_range(c.snap.r_hist, a, b);
      rlo = std::min(rlo, a);
      rhi = std::max(rhi, b);
    }
    rlo = std::min(rlo, std::floor(p.r_c / 0.05) * 0.05);
    if (!(vhi > vlo)) vhi = vlo + 1;
    if (!(rhi > rlo)) rlo = rhi - 0.05;
    const Rect& a = L.hist_v;
    draw_box(g, a.y, a.x, a.h, a.w, "PDF of v (m/s)", st.utf8);
    g.blit(a.y + 1, a.x + 1, draw_histogram_overlay(hv, colours, names, a.h - 2, a.w - 2, st, vlo, vhi));
    const Rect& b = L.hist_r;
    draw_box(g, b.y, b.x, b.h, b.w, "PDF of r", st.utf8);
    g.blit(b.y + 1, b.x + 1, draw_histogram_overlay(hr, colours, names, b.h - 2, b.w - 2, st, rlo, rhi));
  }
}

}  // namespace

Grid compose_compare_screen(const Frame& f, int rows, int cols, const ScreenState& s, const Style& st) {
  const int k = static_cast<int>(f.cols.size());
  const CompareLayout L = compare_layout(rows, cols, k);
  if (L.too_small) return draw_too_small(L.rows, L.cols, L.need_rows, L.need_cols, st.utf8);
  Grid g(L.rows, L.cols);
  {
    std::string t(1, ' ');
    t.append(compare_status_text(f, st.utf8, L.cols - 1));
    g.put(0, 0, t, Color::Default, true);
    for (int c = 0; c < L.cols; ++c) g.at(0, c).reverse = true;
  }
  if (L.compact) {
    draw_compact(g, L, f, s, st);
    draw_message_line(g, f, s, st, L.rows - 1, L.cols,
                      "compact layout (full needs " + std::to_string(kCompareFullCols) +
                          (st.utf8 ? "×" : "x") + std::to_string(compare_full_rows(k)) + "): ");
  } else {
    for (auto draw : {draw_columns, draw_strips, draw_table, draw_plots, draw_pdfs}) draw(g, L, f, s, st);
    draw_message_line(g, f, s, st, L.rows - 1, L.cols, "");
  }
  if (s.help) g.blit(L.help.y, L.help.x, draw_help(L.help.h, L.help.w, st));
  return g;
}

}  // namespace microbed::tui
