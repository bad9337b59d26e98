// The column frame: camera, layout and drawing.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "microbed/render/colormap.hpp"
#include "microbed/run.hpp"
#include "scene_internal.hpp"

namespace microbed::render {

using detail::Theme;

FrameLayout frame_layout(int W, int H) {
  FrameLayout L{};
  L.s = std::min(W / 1280.f, H / 720.f);
  const float s = L.s;
  L.font_px = std::max(9, static_cast<int>(std::lround(15 * s)));
  L.plot_top = std::round(std::max(12.f, 46 * s));
  L.plot_bottom = std::round(H - std::max(10.f, 34 * s));
  L.axis_x = std::round(std::max(30.f, 86 * s));
  L.col_x0 = std::round(L.axis_x + 22 * s);
  L.col_x1 = std::round(L.col_x0 + std::max(24.f, 0.11f * W));
  L.bar_x0 = std::round(L.col_x1 + std::max(14.f, 64 * s));
  L.bar_x1 = std::round(L.bar_x0 + std::max(6.f, 20 * s));
  L.bar_y0 = std::round(L.plot_top + 2.2f * L.font_px);
  L.bar_y1 = L.plot_bottom;
  L.panel_x0 = std::round(L.bar_x1 + std::max(30.f, 96 * s));
  L.panel_x1 = std::round(W - std::max(6.f, 26 * s));
  return L;
}

double ColumnView::value(double z_m) const {
  return scale == FrameOptions::Scale::Log ? (z_m + a0_m) / kD : z_m / kD;
}

std::string ColumnView::axis_title() const {
  return scale == FrameOptions::Scale::Log ? "(z + A₀)/d, log scale" : "z / d";
}

ColumnView column_view(const Snapshot& s, const FrameOptions& opt) {
  const FrameLayout L = frame_layout(opt.width, opt.height);
  ColumnView v;
  v.scale = opt.scale;
  v.a0_m = s.params.a0_m();
  const double a0_d = v.a0_m / kD;
  const int n = std::max(1, static_cast<int>(s.z.size()));
  double top_rod = -1e300;  // z/d of the highest rod top
  for (double z : s.z)
    if (std::isfinite(z)) top_rod = std::max(top_rod, z / kD + 0.5);
  if (top_rod < -1e299) top_rod = n;
  // The natural top: a resting stack plus twice the launch height A0 Γ (a rod leaving the plate at
  // twice its top speed rises 2 A0 Γ); see docs/RENDER.md.
  const double natural = n + 2.0 * s.params.a0_gamma() / kD;
  v.y.p0 = L.plot_bottom;
  v.y.p1 = L.plot_top;
  switch (opt.scale) {
    case FrameOptions::Scale::Follow:
    case FrameOptions::Scale::Linear: {
      v.y.kind = Axis::Kind::Linear;
      v.y.lo = -a0_d - 1.0;
      double need = top_rod + (opt.scale == FrameOptions::Scale::Follow ? 1.5 : 1.0);
      double top;
      if (opt.view_top_d > 0) {
        top = opt.view_top_d;
      } else if (opt.scale == FrameOptions::Scale::Linear) {
        top = v.y.lo + nice_ceil(natural - v.y.lo);
      } else {
        top = v.y.lo + nice_ceil(std::max(need, a0_d + 3.0) - v.y.lo);
      }
      if (need > top) {
        v.extended = opt.scale == FrameOptions::Scale::Linear;
        top = v.y.lo + nice_ceil(need - v.y.lo);
      }
      v.y.hi = top;
      break;
    }
    case FrameOptions::Scale::Log: {
      v.y.kind = Axis::Kind::Symlog;
      v.y.lo = -0.5;
      const double need = top_rod + a0_d + 1.0;  // (z + A0)/d of the highest rod top, plus a margin
      double top = opt.view_top_d > 0 ? opt.view_top_d : nice_ceil(natural + a0_d);
      if (need > top) {
        v.extended = true;
        top = nice_ceil(need);
      }
      v.y.hi = top;
      break;
    }
  }
  return v;
}

double colour_vmax(const Params& p, const FrameOptions& opt) {
  if (opt.v_max > 0) return opt.v_max;
  const double aw = p.a0_m() * p.omega();
  return nice_ceil(2.0 * (aw > 0 ? aw : 0.1));
}

float colour_bar_row(const FrameLayout& L, double v, double vmax) {
  const double f = std::clamp(0.5 + 0.5 * v / vmax, 0.0, 1.0);
  return static_cast<float>(L.bar_y1 - f * (L.bar_y1 - L.bar_y0));
}

namespace {

void pdf_hist(const Histogram& h, std::vector<double>& x, std::vector<double>& y) {
  x.clear();
  y.clear();
  double tot = 0;
  for (double c : h.counts) tot += c;
  const double w = h.bins() > 0 ? (h.hi - h.lo) / h.bins() : 1;
  for (int b = 0; b < h.bins(); ++b) {
    x.push_back(h.lo + (b + 0.5) * w);
    y.push_back(tot > 0 ? h.counts[static_cast<std::size_t>(b)] / (tot * w) : 0);
  }
}

// Merge bins so a small inset shows a readable curve.
void rebin(std::vector<double>& x, std::vector<double>& y, std::size_t max_bins) {
  if (x.size() <= max_bins || max_bins == 0) return;
  const std::size_t k = (x.size() + max_bins - 1) / max_bins;
  std::vector<double> nx, ny;
  for (std::size_t i = 0; i < x.size(); i += k) {
    double sx = 0, sy = 0;
    std::size_t m = 0;
    for (std::size_t j = i; j < std::min(x.size(), i + k); ++j, ++m) {
      sx += x[j];
      sy += y[j];
    }
    nx.push_back(sx / static_cast<double>(m));
    ny.push_back(sy / static_cast<double>(m));
  }
  x.swap(nx);
  y.swap(ny);
}

// The title, or for a comparison panel a swatch and the law in its colour.
void draw_column_title(Canvas& c, const Snapshot& s, const FrameOptions& opt, const FrameLayout& L,
                       const Theme& th) {
  const float sc = L.s;
  const int fs = L.font_px;
  if (opt.label.empty()) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "microbed — %d rods on a vibrating plate", static_cast<int>(s.z.size()));
    c.text(L.axis_x - 40 * sc, std::max(10.f, 26 * sc), buf, static_cast<int>(fs * 1.25f), th.fg,
           HAlign::Left, VAlign::Middle);
  } else {  // a comparison panel: a swatch and the law in its colour
    const Rgba lc = rgb8((opt.label_rgb >> 16) & 255, (opt.label_rgb >> 8) & 255, opt.label_rgb & 255);
    const float ty = std::max(10.f, 26 * sc), x0 = std::max(4.f, L.axis_x - 40 * sc),
                sw = std::round(fs * 1.1f);
    c.rect(x0, ty - sw / 2, x0 + sw, ty + sw / 2, lc);
    c.text(x0 + sw * 1.5f, ty, opt.label, static_cast<int>(fs * 1.35f), lc, HAlign::Left, VAlign::Middle);
  }
}

// The column's backdrop (x from bx0 to bx1), the plate's travel band and the height axis with its title.
void draw_column_backdrop(Canvas& c, const ColumnView& view, const FrameLayout& L, const Theme& th, float bx0,
                          float bx1) {
  const float sc = L.s;
  const int fs = L.font_px;
  c.rect(bx0, L.plot_top, bx1, L.plot_bottom, th.bg2);
  const float band_hi = view.row(view.a0_m), band_lo = view.row(-view.a0_m);
  c.rect(bx0, std::max(L.plot_top, band_hi), bx1, std::min(L.plot_bottom, band_lo), rgb8(40, 45, 56));
  const Ticks yt = view.y.ticks(std::max(3, static_cast<int>((L.plot_bottom - L.plot_top) / (fs * 3.0f))));
  const float lw = std::max(1.f, std::round(1.2f * sc));
  for (double v : yt.major) {
    const float py = std::round(view.y.map(v));
    if (py >= L.plot_top && py <= L.plot_bottom) c.rect(bx0, py, bx1, py + lw, th.grid);
  }
  c.rect(L.axis_x, L.plot_top, L.axis_x + lw, L.plot_bottom + lw, th.axis);
  float wmax = 0;
  for (std::size_t i = 0; i < yt.major.size(); ++i) {
    const float py = std::round(view.y.map(yt.major[i]));
    if (py < L.plot_top - 0.5f || py > L.plot_bottom + 0.5f) continue;
    c.rect(L.axis_x - 7 * sc, py, L.axis_x, py + lw, th.axis);
    wmax = std::max(wmax,
                    c.text(L.axis_x - 10 * sc, py, yt.labels[i], fs, th.fg, HAlign::Right, VAlign::Middle));
  }
  for (double v : yt.minor) {
    const float py = std::round(view.y.map(v));
    if (py >= L.plot_top && py <= L.plot_bottom) c.rect(L.axis_x - 4 * sc, py, L.axis_x, py + lw, th.axis);
  }
  c.text(L.axis_x - 14 * sc - wmax - fs * 0.3f, (L.plot_top + L.plot_bottom) / 2, view.axis_title(), fs,
         th.fg, HAlign::Center, VAlign::Bottom, 90);
}

// The plate: a metal slab whose top surface is at z0(t).
void draw_column_plate(Canvas& c, const Snapshot& s, const ColumnView& view, const FrameLayout& L, float bx0,
                       float bx1) {
  const float top = std::clamp(view.row(s.plate_z), L.plot_top, L.plot_bottom);
  c.rect_vgradient(bx0 + 2, top, bx1 - 2, L.plot_bottom, rgb8(170, 176, 186), rgb8(70, 74, 82));
  c.rect(bx0 + 2, top, bx1 - 2, top + std::max(1.f, 2 * L.s), rgb8(225, 228, 234));
}

// The rods: shaded bodies, coloured by velocity. A rod is at least 3 pixels tall so it stays visible
// at any zoom; its centre is always at the exact row of its centre.
void draw_column_rods(Canvas& c, const Snapshot& s, const ColumnView& view, const FrameLayout& L,
                      double vmax) {
  const float cx = 0.5f * (L.col_x0 + L.col_x1), rw = 0.5f * 0.78f * (L.col_x1 - L.col_x0);
  for (std::size_t i = 0; i < s.z.size(); ++i) {
    const double z = s.z[i];
    if (!std::isfinite(z)) continue;
    float y0 = view.row(z + kD / 2), y1 = view.row(z - kD / 2);
    const float yc = view.row(z);
    if (y1 - y0 < 3) {
      y0 = yc - 1.5f;
      y1 = yc + 1.5f;
    }
    const double v = i < s.v.size() ? s.v[i] : 0.0;
    c.rod(cx - rw, y0, cx + rw, y1, velocity_colour(v, vmax));
  }
}

// The colour bar: one row per pixel, each the exact colour of the velocity at its centre; its ticks and
// title, and each rod's velocity as a tick on its left edge, the plate's as a triangle.
void draw_column_colour_bar(Canvas& c, const Snapshot& s, const FrameLayout& L, const Theme& th,
                            double vmax) {
  const float sc = L.s;
  const int fs = L.font_px;
  for (float y = L.bar_y0; y < L.bar_y1; y += 1) {
    const double f = 1.0 - (y + 0.5 - L.bar_y0) / (L.bar_y1 - L.bar_y0);
    c.rect(L.bar_x0, y, L.bar_x1, y + 1, Colormap::coolwarm().at(f));
  }
  c.frame(L.bar_x0 - 1, L.bar_y0 - 1, L.bar_x1 + 1, L.bar_y1 + 1, 1, th.axis);
  const Ticks vt = linear_ticks(-vmax, vmax, 4);
  for (std::size_t i = 0; i < vt.major.size(); ++i) {
    const float py = std::round(colour_bar_row(L, vt.major[i], vmax));
    c.rect(L.bar_x1 + 1, py, L.bar_x1 + 6 * sc, py + 1, th.axis);
    c.text(L.bar_x1 + 9 * sc, py, vt.labels[i], fs, th.fg, HAlign::Left, VAlign::Middle);
  }
  c.text((L.bar_x0 + L.bar_x1) / 2, L.bar_y0 - 0.9f * fs, "v (m/s)", fs, th.fg, HAlign::Center,
         VAlign::Baseline);
  // Each rod's velocity as a tick on the bar's left edge, the plate's as a triangle.
  for (std::size_t i = 0; i < s.v.size(); ++i) {
    const float py = colour_bar_row(L, s.v[i], vmax);
    c.rect(L.bar_x0 - 7 * sc, py - 0.5f, L.bar_x0 - 1, py + 0.5f, th.fg);
  }
  const float pyp = colour_bar_row(L, s.plate_v, vmax);
  const float tx = L.bar_x0 - 9 * sc;
  c.triangle(tx, pyp, tx - 9 * sc, pyp - 5 * sc, tx - 9 * sc, pyp + 5 * sc, rgb8(225, 228, 234));
}

// The text overlay: time, parameters, λ and Z̄, the plate, collisions and the camera, one line each.
// Returns the row below the last line.
float draw_column_text(Canvas& c, const Snapshot& s, const ColumnView& view, const FrameLayout& L,
                       const Theme& th, double vmax) {
  const Params& p = s.params;
  const int fs = L.font_px;
  char buf[256];
  float y = L.plot_top + fs * 0.2f;
  const float x = L.panel_x0;
  const float dy = fs * 1.55f;
  auto line = [&](const std::string& t, Rgba col) {
    // Shrink a line that would not fit the panel (small frames) rather than clip it.
    int px = fs;
    const float room = L.panel_x1 - x;
    while (px > 7 && c.text_width(t, px) > room) --px;
    c.text(x, y, t, px, col, HAlign::Left, VAlign::Top);
    y += dy;
  };
  std::snprintf(buf, sizeof buf, "t = %.2f cycles   (%s s)", s.t_cycles, num_text(s.time_s, 4).c_str());
  line(buf, th.fg);
  line("Γ = " + num_text(p.gamma, 4) + "     g = " + sci_text(p.g_scale, 3) +
           " g₀     f = " + num_text(p.freq(), 4) + " Hz",
       th.fg);
  line("law " + detail::law_text(p), th.fg);
  line("N = " + std::to_string(p.n) + "     A₀ = " + num_text(p.a0, 3) +
           " d     t_c = " + sci_text(p.tc_s(), 2) + " s     seed " + std::to_string(p.seed),
       th.fg);
  if (s.samples > 0 && std::isfinite(s.lambda)) {
    // Error bars only where the run's own correlation check trusts them (Snapshot::err_factor known and
    // below the warning threshold of `run`); otherwise the caveat in words.
    if (s.err_factor > 0 && s.err_factor < kErrorCorrelationWarn)
      std::snprintf(buf, sizeof buf, "λ = %s ± %s    Z̄ = %s ± %s    (%llu samples)",
                    num_text(s.lambda, 4).c_str(), num_text(s.lambda_err, 2).c_str(),
                    num_text(s.zbar, 4).c_str(), num_text(s.zbar_err, 2).c_str(),
                    static_cast<unsigned long long>(s.samples));
    else
      std::snprintf(buf, sizeof buf, "λ = %s    Z̄ = %s    (%llu samples; error not yet reliable)",
                    num_text(s.lambda, 3).c_str(), num_text(s.zbar, 3).c_str(),
                    static_cast<unsigned long long>(s.samples));
    line(buf, th.fg);
  } else {
    line("λ = —   (no samples yet)", th.muted);
  }
  std::snprintf(buf, sizeof buf, "plate z₀ = %+.2f d, V = %+.4f m/s;  rods resting on it: %d",
                std::fabs(s.plate_z / kD) < 0.005 ? 0.0 : s.plate_z / kD,
                std::fabs(s.plate_v) < 5e-5 ? 0.0 : s.plate_v, s.n_resting);
  line(buf, th.muted);
  if (s.collisions > 0) {
    std::snprintf(buf, sizeof buf, "%llu collisions, %.1f%% made elastic by the TC guard",
                  static_cast<unsigned long long>(s.collisions),
                  100.0 * static_cast<double>(s.tc_elastic) / static_cast<double>(s.collisions));
    line(buf, th.muted);
  }
  const char* cam = view.scale == FrameOptions::Scale::Follow   ? "follow"
                    : view.scale == FrameOptions::Scale::Linear ? "linear"
                                                                : "log";
  std::snprintf(buf, sizeof buf, "camera: %s, top %s d%s;  colour ±%s m/s", cam,
                num_text(view.y.hi, 4).c_str(), view.extended ? " (raised to keep every rod in view)" : "",
                num_text(vmax, 3).c_str());
  line(buf, th.muted);
  return y;
}

// A histogram as a PDF step series over its occupied range only (an r PDF lives near 1), with a few
// empty bins either side, merged to at most 60 bins.
Series pdf_inset_series(const Histogram& h) {
  Series se;
  se.style = Series::Style::Steps;
  pdf_hist(h, se.x, se.y);
  std::size_t a = 0, b = se.y.size();
  while (a < b && se.y[a] <= 0) ++a;
  while (b > a && se.y[b - 1] <= 0) --b;
  const std::size_t margin = std::max<std::size_t>(2, (b - a) / 10);
  a = a > margin ? a - margin : 0;
  b = std::min(se.y.size(), b + margin);
  se.x = std::vector<double>(se.x.begin() + static_cast<std::ptrdiff_t>(a),
                             se.x.begin() + static_cast<std::ptrdiff_t>(b));
  se.y = std::vector<double>(se.y.begin() + static_cast<std::ptrdiff_t>(a),
                             se.y.begin() + static_cast<std::ptrdiff_t>(b));
  rebin(se.x, se.y, 60);
  return se;
}

// Insets below the text (from row iy0 down): the running PDFs of v and r, when there are any and room.
void draw_column_insets(Canvas& c, const Snapshot& s, const FrameLayout& L, const Theme& th, float iy0) {
  const float sc = L.s;
  const int fs = L.font_px;
  const float iy1 = L.plot_bottom;
  const bool hv = s.v_hist.total > 0 && s.v_hist.bins() > 0, hr = s.r_hist.total > 0 && s.r_hist.bins() > 0;
  const int nins = static_cast<int>(hv) + static_cast<int>(hr);
  if (!(nins > 0 && iy1 - iy0 > 8 * fs && L.panel_x1 - L.panel_x0 > 16 * fs)) return;
  const float wi = (L.panel_x1 - L.panel_x0) / static_cast<float>(nins);
  int k = 0;
  const int ifs = std::max(8, static_cast<int>(std::lround(fs * 0.85)));
  auto inset = [&](const Histogram& h, const char* title, const char* xl) {
    PlotSpec ps;
    ps.title = title;
    ps.xlabel = xl;
    ps.series.push_back(pdf_inset_series(h));
    const float x0 = L.panel_x0 + wi * static_cast<float>(k), x1 = x0 + wi - (k + 1 < nins ? fs : 0);
    c.rect(x0, iy0, x1, iy1, th.bg2);
    detail::draw_plot(c, ps, x0, iy0, x1, iy1, th, ifs, sc * 0.85f);
    ++k;
  };
  if (hv) inset(s.v_hist, "PDF of rod velocities", "v (m/s)");
  if (hr) inset(s.r_hist, "PDF of restitution r", "r");
}

}  // namespace

void Renderer::column(const Snapshot& s, const FrameOptions& opt, Image& out) {
  check_size(opt.width, opt.height, "frame size");
  const Theme th = detail::dark_theme();
  const FrameLayout L = frame_layout(opt.width, opt.height);
  const ColumnView view = column_view(s, opt);
  const double vmax = colour_vmax(s.params, opt);
  Canvas& c = canvas_;
  c.begin(opt.width, opt.height, th.bg, opt.samples);
  draw_column_title(c, s, opt, L, th);
  const float pad = std::round(14 * L.s);
  const float bx0 = L.col_x0 - pad, bx1 = L.col_x1 + pad;
  draw_column_backdrop(c, view, L, th, bx0, bx1);
  draw_column_plate(c, s, view, L, bx0, bx1);
  draw_column_rods(c, s, view, L, vmax);
  draw_column_colour_bar(c, s, L, th, vmax);
  const float text_end = draw_column_text(c, s, view, L, th, vmax);
  draw_column_insets(c, s, L, th, text_end + L.font_px * 0.8f);
  c.finish(out);
}

}  // namespace microbed::render
