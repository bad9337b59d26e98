#include "microbed/tui/widgets.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "microbed/law_table.hpp"
#include "microbed/run.hpp"

namespace microbed::tui {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
std::string pad_right(std::string s, int w) {
  const int n = display_width(s);
  if (n < w) s.append(static_cast<size_t>(w - n), ' ');
  return s;
}
}  // namespace

const char* height_scale_name(HeightScale s) {
  switch (s) {
    case HeightScale::Follow:
      return "follow";
    case HeightScale::Fixed:
      return "fixed";
    case HeightScale::Log:
      return "log";
  }
  return "?";
}

std::string fmt_num(double x, int sig) {
  if (!std::isfinite(x)) return "n/a";
  char buf[48];
  const double ax = std::fabs(x);
  if (ax != 0 && (ax < 1e-3 || ax >= 1e5))
    std::snprintf(buf, sizeof buf, "%.*e", std::max(sig - 1, 0), x);
  else
    std::snprintf(buf, sizeof buf, "%.*g", sig, x);
  return buf;
}

std::string fmt_count(double x) {
  if (!std::isfinite(x)) return "n/a";
  char buf[32];
  const double ax = std::fabs(x);
  if (ax >= 1e9)
    std::snprintf(buf, sizeof buf, "%.2fG", x / 1e9);
  else if (ax >= 1e6)
    std::snprintf(buf, sizeof buf, "%.2fM", x / 1e6);
  else if (ax >= 1e4)
    std::snprintf(buf, sizeof buf, "%.1fk", x / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.0f", x);
  return buf;
}

std::string g_label(double g_scale) {
  if (g_scale == 1.0) return "1";
  const double e = std::log10(g_scale);
  if (std::fabs(e - std::round(e)) < 1e-9) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "1e%d", static_cast<int>(std::round(e)));
    return buf;
  }
  return fmt_num(g_scale);
}

// ---------------------------------------------------------------------------------------------
// Heights

double HeightMap::frac(double z) const {
  if (!(hi > lo)) return 0;
  if (scale == HeightScale::Log) {
    const double d = std::max(z - lo, 0.0) / kD;
    return std::log1p(d) / std::log1p((hi - lo) / kD);
  }
  return (z - lo) / (hi - lo);
}

double HeightMap::inverse(double f) const {
  if (scale == HeightScale::Log) return lo + kD * std::expm1(f * std::log1p((hi - lo) / kD));
  return lo + f * (hi - lo);
}

HeightMap height_map(const Params& p, HeightScale s, double top_m) {
  HeightMap hm;
  hm.scale = s;
  const double a0 = p.a0_m();
  hm.lo = -a0 - 0.5 * kD;
  const double stack_top = p.n * kD + a0 + kD;
  hm.hi = std::max({std::isfinite(top_m) ? top_m + kD : 0.0, stack_top, hm.lo + 4 * kD});
  return hm;
}

namespace {
int row_of(const HeightMap& hm, double z, int h) {
  const double f = hm.frac(z);
  int r = h - 1 - static_cast<int>(std::floor(f * h));
  return std::clamp(r, 0, h - 1);
}
}  // namespace

// ---------------------------------------------------------------------------------------------
// Column

Grid draw_column(const Snapshot& s, const HeightMap& hm, int h, int w, const Style& st) {
  Grid g(std::max(h, 0), std::max(w, 0));
  if (h < 2 || w < 4) return g;
  const int axis_w = w >= 12 ? 6 : 0;
  const int area_x = axis_w, area_w = w - axis_w;
  // Height axis: z* of the rod above its resting place is not one number per row, so label the
  // plain height above the plate's mean position in units of d, every ~4 rows.
  if (axis_w) {
    for (int r = 0; r < h; r += 4) {
      const double f = 1.0 - (r + 0.5) / h;
      double zd = hm.inverse(f) / kD;
      if (std::fabs(zd) < 0.5) zd = 0;  // no "-0"
      char buf[16];
      if (std::fabs(zd) >= 1000)
        std::snprintf(buf, sizeof buf, "%4.0fk", zd / 1000);
      else
        std::snprintf(buf, sizeof buf, "%5.0f", zd);
      g.put(r, 0, buf, Color::Default);
      g.set(r, 5, st.utf8 ? "┤" : "+");
    }
    for (int r = 0; r < h; ++r)
      if (r % 4) g.set(r, 5, st.utf8 ? "│" : "|");
    if (h >= 6) g.put(1, 1, " z/d", Color::Default);  // the axis' unit, under its top label
  }
  // The plate.
  const int prow = row_of(hm, s.plate_z, h);
  for (int c = area_x; c < area_x + area_w; ++c) g.set(prow, c, st.utf8 ? "▀" : "=", Color::Yellow, true);
  for (int r = prow + 1; r < h; ++r)
    for (int c = area_x; c < area_x + area_w; ++c) g.set(r, c, st.utf8 ? "░" : ".", Color::Yellow);
  // The rods: count and mean velocity per row.
  std::vector<int> count(static_cast<size_t>(h), 0);
  std::vector<double> vsum(static_cast<size_t>(h), 0.0);
  int above = 0;
  for (size_t i = 0; i < s.z.size(); ++i) {
    if (hm.frac(s.z[i]) >= 1.0) ++above;
    int r = row_of(hm, s.z[i], h);
    if (r == prow && prow > 0) r = prow - 1;  // a rod on the plate sits just above its row
    ++count[static_cast<size_t>(r)];
    vsum[static_cast<size_t>(r)] += i < s.v.size() ? s.v[i] : 0.0;
  }
  const double vscale = std::max(s.params.a0_m() * 0.5, 1e-12);  // colour threshold ~ A0 (in m/s·s)
  const int rod_w = std::clamp(area_w / 2, 2, 8);
  const int rx = area_x + (area_w - rod_w) / 2;
  for (int r = 0; r < h; ++r) {
    const int n = count[static_cast<size_t>(r)];
    if (!n) continue;
    const double vm = vsum[static_cast<size_t>(r)] / n;
    // Colour by the sign of the velocity, white when nearly at rest relative to the scale A0·(1/s).
    Color c = Color::White;
    if (vm > vscale)
      c = Color::Red;
    else if (vm < -vscale)
      c = Color::Blue;
    for (int k = 0; k < rod_w; ++k) g.set(r, rx + k, st.utf8 ? "█" : "#", c, true);
    if (n > 1) {
      std::string num = n > 99 ? "99+" : std::to_string(n);
      g.put(r, rx + (rod_w - display_width(num)) / 2, num, Color::Default, true);
      for (int k = 0; k < display_width(num); ++k)
        g.at(r, rx + (rod_w - display_width(num)) / 2 + k).reverse = true;
    }
  }
  if (above) {
    std::string a(st.utf8 ? "▲" : "^");
    a.append(std::to_string(above));
    g.put(0, area_x, a, Color::Magenta, true);
  }
  return g;
}

// ---------------------------------------------------------------------------------------------
// Space-time

Grid draw_spacetime(const std::vector<TraceSample>& trace, const HeightMap& hm, int h, int w, const Style& st,
                    Color rods) {
  DotCanvas cv(std::max(h, 0), std::max(w, 0), st.utf8);
  const int W = cv.width_px(), H = cv.height_px();
  if (W <= 0 || H <= 0) return cv.grid();
  const int n = static_cast<int>(trace.size());
  auto py_of = [&](double z) {
    const double f = hm.frac(z);
    return H - 1 - static_cast<int>(std::floor(std::clamp(f, 0.0, 0.999999) * H));
  };
  for (int k = std::max(0, n - W); k < n; ++k) {
    const int px = W - (n - k);
    const auto& s = trace[static_cast<size_t>(k)];
    cv.dot(px, py_of(s.plate_z), Color::Yellow, 0, '~');
    for (double z : s.z) cv.dot(px, py_of(z), rods, 1, 'o');
  }
  return cv.grid();
}

// ---------------------------------------------------------------------------------------------
// Observables

double observable_value(const SeriesPoint& p, Observable which) {
  return which == Observable::Lambda ? p.lambda : which == Observable::Zbar ? p.zbar : p.tau_d_f;
}
double observable_error(const SeriesPoint& p, Observable which) {
  return which == Observable::Lambda ? p.lambda_err : which == Observable::Zbar ? p.zbar_err : p.tau_d_f_err;
}
std::string observable_name(Observable which, bool utf8) {
  if (which == Observable::Lambda) return utf8 ? "λ" : "lambda";
  if (which == Observable::Zbar) return utf8 ? "Z̄" : "Zbar";
  return utf8 ? "τ_D f" : "tauD*f";
}

namespace {
Color colour_of(Observable which) {
  return which == Observable::Lambda ? Color::Green
         : which == Observable::Zbar ? Color::Cyan
                                     : Color::Magenta;
}
}  // namespace

Grid draw_series_plot(const std::vector<SeriesLine>& lines, Observable which, int h, int w, const Style& st) {
  Grid g(std::max(h, 0), std::max(w, 0));
  const int gutter = 8, pw = w - gutter;
  if (h < 2 || pw < 4) return g;
  double ymin = INFINITY, ymax = -INFINITY, t0 = INFINITY, t1 = -INFINITY;
  for (const SeriesLine& l : lines)
    for (const auto& p : *l.series) {
      const double y = observable_value(p, which);
      if (!std::isfinite(y)) continue;
      ymin = std::min(ymin, y);
      ymax = std::max(ymax, y);
      t0 = std::min(t0, p.t_cycles);
      t1 = std::max(t1, p.t_cycles);
    }
  if (!(ymax >= ymin)) {
    g.put(h / 2, gutter, "(no samples yet)");
    return g;
  }
  const double yscale = std::max(std::fabs(ymin), std::fabs(ymax));
  if (yscale == 0 || ymax - ymin <= 1e-9 * yscale) {  // flat: give it a visible range
    const double pad = yscale > 0 ? 0.05 * yscale : 1.0;
    ymin -= pad;
    ymax += pad;
  }
  auto tick = [&](double y) {  // at most gutter-1 characters
    std::string t = fmt_num(y);
    if (display_width(t) > gutter - 1) t = fmt_num(y, 2);
    if (display_width(t) > gutter - 1) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.0e", y);
      t = buf;
    }
    return pad_right(t, gutter - 1);
  };
  g.put(0, 0, tick(ymax));
  g.put(h - 1, 0, tick(ymin));
  for (int r = 0; r < h; ++r) g.set(r, gutter - 1, st.utf8 ? "│" : "|");
  DotCanvas cv(h, pw, st.utf8);
  const int W = cv.width_px(), H = cv.height_px();
  auto py_of = [&](double y) {
    return H - 1 - static_cast<int>(std::lround((y - ymin) / (ymax - ymin) * (H - 1)));
  };
  auto px_of = [&](double t) {
    return t1 > t0 ? static_cast<int>(std::lround((t - t0) / (t1 - t0) * (W - 1))) : W - 1;
  };
  for (std::size_t i = 0; i < lines.size(); ++i) {
    int lpx = -1, lpy = 0;
    for (const auto& p : *lines[i].series) {
      const double y = observable_value(p, which);
      if (!std::isfinite(y)) continue;
      const int px = px_of(p.t_cycles), py = py_of(y);
      if (lpx >= 0 && px > lpx) {  // join with a straight segment
        for (int x = lpx; x <= px; ++x) {
          const double a = double(x - lpx) / (px - lpx);
          cv.dot(x, static_cast<int>(std::lround(lpy + a * (py - lpy))), lines[i].colour, static_cast<int>(i),
                 '*');
        }
      } else {
        cv.dot(px, py, lines[i].colour, static_cast<int>(i), '*');
      }
      lpx = px;
      lpy = py;
    }
  }
  g.blit(0, gutter, cv.grid());
  return g;
}

Grid draw_series(const std::vector<SeriesPoint>& series, Observable which, int h, int w, const Style& st) {
  Grid g(std::max(h, 0), std::max(w, 0));
  if (h < 1 || w < 8) return g;
  std::string head = observable_name(which, st.utf8) + " = ";
  double cur = kNaN, err = kNaN;
  if (!series.empty()) {
    cur = observable_value(series.back(), which);
    err = observable_error(series.back(), which);
  }
  head += fmt_num(cur, 4);
  // λ's and Z̄'s error bars are shown only once the run's correlation check trusts them: while the batches
  // are not much longer than τ_D f they are probably several times too small (docs/TUI.md), and so is
  // any bar before the check can be made. τ_D f's paired error bar is always shown.
  const bool trusted = which == Observable::TauDf || (!series.empty() && series.back().err_known &&
                                                      series.back().err_factor < kErrorCorrelationWarn);
  // A narrow panel gets the shorter forms rather than a header cut mid-word.
  const std::string value = head;
  if (std::isfinite(err) && trusted)
    head += (st.utf8 ? " ± " : " +- ") + fmt_num(err, 2);
  else if (std::isfinite(err))
    for (const char* caveat : {" (error not yet reliable)", " (error unreliable)"}) {
      head = value + caveat;
      if (display_width(head) <= w) break;
    }
  if (display_width(head) > w) head = value;
  g.put(0, 0, head, colour_of(which), true);
  if (h < 3) return g;
  double t0 = INFINITY, t1 = -INFINITY;
  for (const auto& p : series)
    if (std::isfinite(observable_value(p, which))) {
      t0 = std::min(t0, p.t_cycles);
      t1 = std::max(t1, p.t_cycles);
    }
  if (which == Observable::Lambda &&
      t1 > t0) {  // the time span of the plots, right-aligned on the first header
    char span[64];
    std::snprintf(span, sizeof span, "t = %.1f .. %.1f cyc", t0, t1);
    const int x = w - display_width(span);
    if (x > display_width(head) + 2) g.put(0, x, span);
  }
  g.blit(1, 0, draw_series_plot({SeriesLine{&series, colour_of(which)}}, which, h - 1, w, st));
  return g;
}

Grid draw_observables(const std::vector<SeriesPoint>& series, int h, int w, const Style& st) {
  Grid g(std::max(h, 0), std::max(w, 0));
  if (h <= 0 || w <= 0) return g;
  if (h >= 9) {
    const int each = h / 3;
    for (int k = 0; k < 3; ++k) {
      const int hh = k < 2 ? each : h - 2 * each;
      g.blit(k * each, 0, draw_series(series, kPlottedObservables[k], hh, w, st));
    }
  } else {
    const int each = w / 3;
    for (int k = 0; k < 3; ++k) {
      const int ww = k < 2 ? each - 1 : w - 2 * each;
      g.blit(0, k * each, draw_series(series, kPlottedObservables[k], h, ww, st));
    }
  }
  return g;
}

// ---------------------------------------------------------------------------------------------
// Histograms

void r_view_range(const Histogram& hgm, double& lo, double& hi) {
  lo = 0.8;
  hi = hgm.hi;
  for (int b = 0; b < hgm.bins(); ++b)
    if (hgm.counts[static_cast<size_t>(b)] > 0) {
      const double edge = hgm.lo + b * hgm.width();
      lo = std::floor(edge / 0.05 + 1e-9) * 0.05;
      break;
    }
  lo = std::clamp(lo, hgm.lo, hgm.hi - 0.05);
  if (hi <= lo) hi = lo + 0.05;
}

void v_view_range(const Histogram& hgm, double& lo, double& hi) {
  lo = hgm.lo;
  hi = hgm.hi;
  int first = -1, last = -1;
  for (int b = 0; b < hgm.bins(); ++b)
    if (hgm.counts[static_cast<size_t>(b)] > 0) {
      if (first < 0) first = b;
      last = b;
    }
  if (first < 0 || !(hgm.hi > hgm.lo)) return;
  const double a =
      std::max(std::fabs(hgm.lo + first * hgm.width()), std::fabs(hgm.lo + (last + 1) * hgm.width()));
  const double step = (hgm.hi - hgm.lo) / 20;
  const double m = std::max(step, std::ceil(a / step - 1e-9) * step);
  lo = std::max(hgm.lo, -m);
  hi = std::min(hgm.hi, m);
}

std::vector<double> density_columns(const Histogram& h, double lo, double hi, int n) {
  std::vector<double> dens(static_cast<std::size_t>(std::max(n, 0)), 0.0);
  double total = 0;
  for (double c : h.counts) total += c;
  if (n <= 0 || total <= 0 || h.bins() == 0 || !(hi > lo)) return dens;
  const double cw = (hi - lo) / n, bw = h.width();
  for (int b = 0; b < h.bins(); ++b) {
    const double c = h.counts[static_cast<std::size_t>(b)];
    if (c <= 0) continue;
    const double b0 = h.lo + b * bw, b1 = b0 + bw;
    const int c0 = std::max(0, static_cast<int>(std::floor((b0 - lo) / cw)));
    const int c1 = std::min(n - 1, static_cast<int>(std::floor((b1 - lo) / cw)));
    for (int k = c0; k <= c1; ++k) {
      const double a0 = lo + k * cw, a1 = a0 + cw;
      const double ov = std::min(a1, b1) - std::max(a0, b0);
      if (ov > 0) dens[static_cast<std::size_t>(k)] += c * ov / bw;
    }
  }
  for (double& d : dens) d /= total * cw;
  return dens;
}

Grid draw_histogram(const Histogram& hgm, int h, int w, const Style& st, double mark, double x_lo,
                    double x_hi, const std::string& label) {
  Grid g(std::max(h, 0), std::max(w, 0));
  if (h < 2 || w < 8) return g;
  const double lo = std::isfinite(x_lo) ? x_lo : hgm.lo, hi = std::isfinite(x_hi) ? x_hi : hgm.hi;
  const int ph = h - 1;
  double in_total = 0;
  for (double c : hgm.counts) in_total += c;
  // Bottom line: range and label.
  const std::string lo_s = fmt_num(lo), hi_s = fmt_num(hi);
  g.put(h - 1, 0, lo_s);
  g.put(h - 1, w - display_width(hi_s), hi_s);
  if (!label.empty()) g.put(h - 1, (w - display_width(label)) / 2, label);
  if (in_total <= 0 || hgm.bins() == 0 || !(hi > lo)) {
    g.put(ph / 2, std::max(0, (w - 9) / 2), "(no data)");
    return g;
  }
  // Density per display column by overlap with the histogram's bins.
  const double cw = (hi - lo) / w;
  std::vector<double> dens = density_columns(hgm, lo, hi, w);
  double peak = 0;
  for (double d : dens) peak = std::max(peak, d);
  static const char* kBlocks[9] = {" ", "▁", "▂", "▃", "▄", "▅", "▆", "▇", "█"};
  const int mark_col = std::isfinite(mark) && mark >= lo && mark <= hi
                           ? std::min(w - 1, static_cast<int>(std::floor((mark - lo) / cw + 1e-9)))
                           : -1;
  // Bars fill rows 1..ph-1; row 0 carries the peak density.
  const int bar_rows = ph - 1;
  for (int k = 0; k < w; ++k) {
    const double level = peak > 0 ? dens[static_cast<size_t>(k)] / peak * bar_rows * 8 : 0;
    for (int r = 0; r < bar_rows; ++r) {
      const int row = ph - 1 - r;
      const int fill = std::clamp(static_cast<int>(std::lround(level - r * 8.0)), 0, 8);
      if (st.utf8) {
        if (fill > 0) g.set(row, k, kBlocks[fill], Color::Green);
      } else if (fill >= 4) {
        g.set(row, k, "#", Color::Green);
      }
      if (k == mark_col && fill == 0) g.set(row, k, st.utf8 ? "│" : "|", Color::Red, true);
    }
  }
  g.put(0, 0, "peak " + fmt_num(peak), Color::Default);
  if (mark_col >= 0) {
    // Bars in the marked column turn red; its value goes on the bottom line when there is room.
    for (int r = 1; r < ph; ++r)
      if (g.at(r, mark_col).ch != " ") g.at(r, mark_col).fg = Color::Red;
    const std::string ms = fmt_num(mark);
    const int mw = display_width(ms);
    int x = std::clamp(mark_col - mw / 2, 0, w - mw);
    bool free = true;
    for (int k = x - 1; k <= x + mw; ++k)
      if (k >= 0 && k < w && g.at(h - 1, k).ch != " ") free = false;
    if (free) g.put(h - 1, x, ms, Color::Red, true);
  }
  return g;
}

// ---------------------------------------------------------------------------------------------
// Status, help, too small

std::string fit_status(const std::vector<StatusPart>& parts, int width, bool utf8) {
  const auto join = [&](bool brief, bool narrow, int max_rank) {
    const char* sep = narrow ? (utf8 ? "│" : "|") : (utf8 ? " │ " : " | ");
    std::string s;
    for (const StatusPart& p : parts) {
      if (p.rank > max_rank) continue;
      if (!s.empty()) s += sep;
      s += brief ? p.brief : p.full;
    }
    return s;
  };
  int top = 0;
  for (const StatusPart& p : parts) top = std::max(top, p.rank);
  if (width <= 0) return join(false, false, top);
  const std::pair<bool, bool> tries[] = {{false, false}, {true, false}, {true, true}};  // brief, narrow
  for (const auto& [brief, narrow] : tries)
    if (const std::string s = join(brief, narrow, top); display_width(s) <= width) return s;
  for (int r = top - 1; r >= 0; --r)
    if (const std::string s = join(true, true, r); display_width(s) <= width || r == 0) return s;
  return join(true, true, 0);
}

std::string status_text(const Frame& f, bool utf8, int width) {
  const Params& p = f.snap.params;
  char buf[96];
  std::vector<StatusPart> parts;
  parts.push_back({"N=" + std::to_string(p.n), "N=" + std::to_string(p.n), 8});
  std::string law(law_name(p.law)), brief = law;
  if (p.law == Law::Crc)
    std::snprintf(buf, sizeof buf, " r_c=%.3f", p.r_c);
  else if (p.law == Law::Random)
    std::snprintf(buf, sizeof buf, " (P(r) %zu bins)", p.r_pdf_density.size());
  else if (p.law == Law::Table)
    std::snprintf(buf, sizeof buf, " %.60s (%zu rows)",
                  std::filesystem::path(p.r_table).filename().string().c_str(), p.r_table_v.size());
  else
    std::snprintf(buf, sizeof buf, utf8 ? " ε=%.3f" : " eps=%.3f", p.eps);
  law += buf;
  if (p.law == Law::Crc) brief += " r_c=" + fmt_num(p.r_c);
  if (p.law == Law::Vdrc || p.law == Law::Bizon || p.law == Law::McNamaraFalcon)
    brief += (utf8 ? " ε=" : " eps=") + fmt_num(p.eps);
  parts.push_back({law, brief, 5});
  std::snprintf(buf, sizeof buf, utf8 ? "Γ=%.2f" : "G=%.2f", p.gamma);
  parts.push_back({buf, (utf8 ? "Γ=" : "G=") + fmt_num(p.gamma), 6});
  parts.push_back({"g=" + g_label(p.g_scale) + " g0", "g=" + g_label(p.g_scale), 7});
  parts.push_back({"tc=" + fmt_num(p.tc_s(), 2) + "s", "tc=" + fmt_num(p.tc_s(), 2), 9});
  std::snprintf(buf, sizeof buf, "t=%.1f cyc", f.snap.t_cycles);
  parts.push_back({buf, buf, 1});
  std::snprintf(buf, sizeof buf, "TC %.1f%%%s", 100.0 * f.tc_fraction, f.tc_fraction > 0.1 ? "!" : "");
  const std::string tc = buf;
  const std::string rate = fmt_count(f.snap.collisions_per_s) + " coll/s";
  parts.push_back({rate, rate, 3});
  parts.push_back({tc, tc, 2});
  std::string state = status_state(f, utf8), state_brief = state;
  if (f.error.empty() && !f.paused) {  // "RUNNING 5 cyc/s (lag) | REC 3 frames" -> "RUNNING | REC 3"
    state_brief = "RUNNING";
    if (f.recording) state_brief += std::string(utf8 ? " ● REC " : " * REC ") + std::to_string(f.rec_frames);
  }
  parts.push_back({state, state_brief, 0});
  return fit_status(parts, width, utf8);
}

std::string status_state(const Frame& f, bool utf8) {
  std::string s;
  if (!f.error.empty())
    s += "ERROR";
  else if (f.paused)
    s += "PAUSED";
  else {
    s += "RUNNING ";
    s += f.speed > 0 ? fmt_num(f.speed) + " cyc/s" : std::string("max");
    if (f.lagging) s += " (lag)";
  }
  if (f.recording)
    s += std::string(utf8 ? " │ ● REC " : " | * REC ") + std::to_string(f.rec_frames) + " frames";
  return s;
}

const std::vector<std::pair<std::string, std::string>>& key_help() {
  // Descriptions fit the help box at the minimum terminal width (64 columns).
  static const std::vector<std::pair<std::string, std::string>> k = {
      {"? h", "this help (any key closes it)"},
      {"q", "quit (Ctrl-C too), restoring the terminal"},
      {"space", "pause / run"},
      {". c", "one event / one plate cycle (then paused)"},
      {"+ - Up Down", "Gamma up / down by 0.1 (fine)"},
      {"] [ PgUp PgDn", "Gamma up / down by 1 (coarse)"},
      {"g G", "g_scale next / prev: 1, 1e-2, 1e-3, 1e-4"},
      {"l L", "law next / prev (run --help lists the laws)"},
      {"N n", "N up / down by 1 (a fresh column)"},
      {"E e", "eps (crc: r_c) up / down by 0.01"},
      {"T t", "t_c x10 / /10"},
      {"S s f", "faster / slower / as fast as possible on-off"},
      {"r", "reset statistics"},
      {"x", "new seed: a fresh column from t = 0"},
      {"v", "column height scale: follow, fixed, log"},
      {"p w", "save a PNG / the data (JSON+CSV), every law"},
      {"R", "record frames (PNG, then mp4) on / off"},
      {"Tab", "compare mode: select a column (l L: its law)"},
  };
  return k;
}

Grid draw_help(int h, int w, const Style& st) {
  Grid g(std::max(h, 0), std::max(w, 0));
  if (h < 3 || w < 10) return g;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) g.set(r, c, " ");
  // Text goes into an inner grid so it can never overwrite the border.
  Grid in(h - 2, w - 3);
  int r = 0;
  for (const auto& [key, what] : key_help()) {
    if (r >= in.rows()) break;
    in.put(r, 1, key, Color::Yellow, true);
    in.put(r, 16, what);
    ++r;
  }
  if (r + 1 < in.rows()) in.put(in.rows() - 1, 1, "A change restarts the statistics and says so below.");
  g.blit(1, 1, in);
  draw_box(g, 0, 0, h, w, "keys (any key closes)", st.utf8, Color::Cyan);
  return g;
}

Grid draw_too_small(int rows, int cols, int need_rows, int need_cols, bool utf8) {
  Grid g(std::max(rows, 0), std::max(cols, 0));
  if (rows <= 0 || cols <= 0) return g;
  const std::string x = utf8 ? "×" : "x";
  const std::vector<std::string> lines = {
      "terminal too small: need " + std::to_string(need_cols) + x + std::to_string(need_rows),
      "have " + std::to_string(cols) + x + std::to_string(rows),
      "resize, or press q to quit",
  };
  const int n = std::min(rows, static_cast<int>(lines.size()));
  const int y0 = std::max(0, (rows - n) / 2);
  for (int k = 0; k < n; ++k) {
    const int len = display_width(lines[static_cast<size_t>(k)]);
    g.put(y0 + k, std::max(0, (cols - len) / 2), lines[static_cast<size_t>(k)],
          k == 0 ? Color::Red : Color::Default, k == 0);
  }
  return g;
}

}  // namespace microbed::tui
