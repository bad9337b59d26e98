// Line and histogram plots, and the axes shared by every scene.
#include <algorithm>
#include <cmath>
#include <limits>

#include "microbed/render/colormap.hpp"
#include "scene_internal.hpp"

namespace microbed::render::detail {

Theme dark_theme() {
  return {rgb8(20, 23, 29), rgb8(31, 35, 43),    rgb8(230, 232, 236),    rgb8(150, 156, 168),
          rgb8(48, 53, 63), rgb8(140, 146, 158), rgb8(26, 29, 36, 0.92f)};
}
Theme light_theme() {
  return {rgb8(255, 255, 255), rgb8(250, 250, 250), rgb8(25, 25, 25),         rgb8(60, 60, 60),
          rgb8(228, 228, 228), rgb8(110, 110, 110), rgb8(255, 255, 255, 0.9f)};
}

bool clip_segment(float& x0, float& y0, float& x1, float& y1, float rx0, float ry0, float rx1, float ry1) {
  float t0 = 0, t1 = 1;
  const float dx = x1 - x0, dy = y1 - y0;
  const float p[4] = {-dx, dx, -dy, dy};
  const float q[4] = {x0 - rx0, rx1 - x0, y0 - ry0, ry1 - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const float r = q[i] / p[i];
    if (p[i] < 0) {
      if (r > t1) return false;
      t0 = std::max(t0, r);
    } else {
      if (r < t0) return false;
      t1 = std::min(t1, r);
    }
  }
  const float ox = x0, oy = y0;
  x0 = ox + t0 * dx;
  y0 = oy + t0 * dy;
  x1 = ox + t1 * dx;
  y1 = oy + t1 * dy;
  return true;
}

void draw_axes(Canvas& c, const Axis& x, const Axis& y, const Theme& th, int fs, float s, bool grid,
               const std::string& xlabel, const std::string& ylabel) {
  const float L = std::min(x.p0, x.p1), R = std::max(x.p0, x.p1);
  const float T = std::min(y.p0, y.p1), B = std::max(y.p0, y.p1);
  const float lw = std::max(1.f, std::round(1.2f * s));
  const float tick = std::max(3.f, 7 * s), mtick = std::max(2.f, 4 * s);
  const Ticks xt = x.ticks(std::max(3, static_cast<int>((R - L) / (fs * 6.0f))));
  const Ticks yt = y.ticks(std::max(3, static_cast<int>((B - T) / (fs * 3.2f))));
  if (grid) {
    for (double v : xt.major) {
      const float px = std::round(x.map(v));
      if (px > L + 1 && px < R - 1) c.rect(px, T, px + lw, B, th.grid);
    }
    for (double v : yt.major) {
      const float py = std::round(y.map(v));
      if (py > T + 1 && py < B - 1) c.rect(L, py, R, py + lw, th.grid);
    }
  }
  c.frame(L, T, R + lw, B + lw, lw, th.axis);
  float max_label_w = 0;
  for (std::size_t i = 0; i < xt.major.size(); ++i) {
    const float px = std::round(x.map(xt.major[i]));
    if (px < L - 0.5f || px > R + 0.5f) continue;
    c.rect(px, B, px + lw, B + tick, th.axis);
    c.text(px + lw / 2, B + tick + 2 * s, xt.labels[i], fs, th.fg, HAlign::Center, VAlign::Top);
  }
  for (double v : xt.minor) {
    const float px = std::round(x.map(v));
    if (px >= L && px <= R) c.rect(px, B, px + lw, B + mtick, th.axis);
  }
  for (std::size_t i = 0; i < yt.major.size(); ++i) {
    const float py = std::round(y.map(yt.major[i]));
    if (py < T - 0.5f || py > B + 0.5f) continue;
    c.rect(L - tick, py, L, py + lw, th.axis);
    max_label_w = std::max(max_label_w, c.text(L - tick - 3 * s, py + lw / 2, yt.labels[i], fs, th.fg,
                                               HAlign::Right, VAlign::Middle));
  }
  for (double v : yt.minor) {
    const float py = std::round(y.map(v));
    if (py >= T && py <= B) c.rect(L - mtick, py, L, py + lw, th.axis);
  }
  if (!xlabel.empty())
    c.text((L + R) / 2, B + tick + 2 * s + fs * 1.35f, xlabel, fs, th.fg, HAlign::Center, VAlign::Top);
  if (!ylabel.empty())
    c.text(L - tick - 6 * s - max_label_w - fs * 0.6f, (T + B) / 2, ylabel, fs, th.fg, HAlign::Center,
           VAlign::Bottom, 90);
}

namespace {

bool usable(double v, bool log) {
  return std::isfinite(v) && (!log || v > 0);
}

void data_range(const PlotSpec& spec, bool along_y, double& lo, double& hi) {
  const bool log = along_y ? spec.logy : spec.logx;
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (const Series& se : spec.series) {
    const auto& v = along_y ? se.y : se.x;
    for (std::size_t i = 0; i < v.size() && i < (along_y ? se.x.size() : se.y.size()); ++i) {
      double a = v[i], b = v[i];
      if (along_y && i < se.yerr.size() && std::isfinite(se.yerr[i])) {
        a -= se.yerr[i];
        b += se.yerr[i];
        if (log && !(a > 0)) a = v[i];
      }
      if (!along_y && se.style == Series::Style::Steps && se.x.size() > 1) {  // bins reach half a step out
        const double h = 0.5 * std::fabs(se.x[1] - se.x[0]);
        if (!log) {
          a -= h;
          b += h;
        }
      }
      for (double w : {a, b})
        if (usable(w, log)) {
          lo = std::min(lo, w);
          hi = std::max(hi, w);
        }
    }
  }
  const double fixed_lo = along_y ? spec.y_lo : spec.x_lo, fixed_hi = along_y ? spec.y_hi : spec.x_hi;
  if (!std::isfinite(lo)) {  // no data
    lo = log ? 0.1 : 0;
    hi = log ? 10 : 1;
  }
  if (log) {
    if (hi <= lo) {
      lo /= 2;
      hi *= 2;
    }
    const double f = std::pow(hi / lo, 0.04);
    lo /= f;
    hi *= f;
  } else {
    if (hi <= lo) {
      const double d = lo == 0 ? 1 : std::fabs(lo) * 0.1;
      lo -= d;
      hi += d;
    }
    const double pad = 0.05 * (hi - lo);
    // Keep a zero baseline when the data start at zero (histograms, PDFs).
    lo = (lo >= 0 && lo - pad < 0) ? 0 : lo - pad;
    hi += pad;
  }
  if (std::isfinite(fixed_lo) && (!log || fixed_lo > 0)) lo = fixed_lo;
  if (std::isfinite(fixed_hi) && (!log || fixed_hi > 0)) hi = fixed_hi;
  if (!(hi > lo)) hi = lo + (log ? lo : 1);
}

void marker(Canvas& c, int kind, float x, float y, float r, Rgba col, Rgba edge) {
  switch (kind % 5) {
    case 0:
      c.disc(x, y, r + 1, edge);
      c.disc(x, y, r, col);
      break;
    case 1:
      c.rect(x - r - 1, y - r - 1, x + r + 1, y + r + 1, edge);
      c.rect(x - r, y - r, x + r, y + r, col);
      break;
    case 2:
      c.triangle(x, y - r * 1.5f, x + r * 1.3f, y + r * 0.9f, x - r * 1.3f, y + r * 0.9f, col);
      break;
    case 3:
      c.triangle(x, y - r * 1.4f, x + r * 1.1f, y, x - r * 1.1f, y, col);
      c.triangle(x, y + r * 1.4f, x + r * 1.1f, y, x - r * 1.1f, y, col);
      break;
    case 4:
      c.triangle(x, y + r * 1.5f, x + r * 1.3f, y - r * 0.9f, x - r * 1.3f, y - r * 0.9f, col);
      break;
  }
}

}  // namespace

void draw_plot(Canvas& c, const PlotSpec& spec, float x0, float y0, float x1, float y1, const Theme& th,
               int fs, float s) {
  const int tfs = static_cast<int>(std::round(fs * 1.2f));
  const float top = y0 + (spec.title.empty() ? fs * 0.8f : tfs * 2.0f);
  const float left = x0 + fs * (spec.ylabel.empty() ? 4.2f : 5.8f);
  const float bottom = y1 - fs * (spec.xlabel.empty() ? 2.4f : 3.8f);
  const float right = x1 - fs * 1.2f;
  if (!spec.title.empty())
    c.text((left + right) / 2, y0 + tfs * 0.6f, spec.title, tfs, th.fg, HAlign::Center, VAlign::Top);
  if (right - left < 10 || bottom - top < 10) return;
  Axis ax, ay;
  ax.kind = spec.logx ? Axis::Kind::Log : Axis::Kind::Linear;
  ay.kind = spec.logy ? Axis::Kind::Log : Axis::Kind::Linear;
  data_range(spec, false, ax.lo, ax.hi);
  data_range(spec, true, ay.lo, ay.hi);
  ax.p0 = left;
  ax.p1 = right;
  ay.p0 = bottom;
  ay.p1 = top;
  draw_axes(c, ax, ay, th, fs, s, true, spec.xlabel, spec.ylabel);

  const float lw = std::max(1.f, 1.8f * s);
  const float mr = std::max(3.f, 3.6f * s);
  bool any = false;
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    const Series& se = spec.series[k];
    const Rgba col = Colormap::tab10().entry(static_cast<int>(k));
    const std::size_t n = std::min(se.x.size(), se.y.size());
    auto ok = [&](std::size_t i) { return usable(se.x[i], spec.logx) && usable(se.y[i], spec.logy); };
    auto seg = [&](float a0, float b0, float a1, float b1, float w) {
      if (clip_segment(a0, b0, a1, b1, left, top, right, bottom)) c.line(a0, b0, a1, b1, w, col);
    };
    const bool lines = se.style == Series::Style::Line || se.style == Series::Style::LineMarkers;
    const bool marks = se.style == Series::Style::Markers || se.style == Series::Style::LineMarkers;
    if (se.style == Series::Style::Steps) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!ok(i)) continue;
        const double h_lo = i > 0 ? 0.5 * (se.x[i] - se.x[i - 1]) : (n > 1 ? 0.5 * (se.x[1] - se.x[0]) : 0.5);
        const double h_hi = i + 1 < n ? 0.5 * (se.x[i + 1] - se.x[i]) : h_lo;
        double xa = se.x[i] - h_lo, xb = se.x[i] + h_hi;
        if (spec.logx) {
          xa = std::sqrt(se.x[i] * (i > 0 ? se.x[i - 1] : se.x[i] * se.x[i] / se.x[std::min(i + 1, n - 1)]));
          xb = std::sqrt(se.x[i] * (i + 1 < n ? se.x[i + 1] : se.x[i] * se.x[i] / se.x[i > 0 ? i - 1 : i]));
          if (!(xa > 0) || !(xb > 0)) continue;
        }
        const float py = ay.map(se.y[i]);
        seg(ax.map(xa), py, ax.map(xb), py, lw);
        if (i + 1 < n && ok(i + 1)) seg(ax.map(xb), py, ax.map(xb), ay.map(se.y[i + 1]), lw);
        any = true;
      }
    }
    if (lines)
      for (std::size_t i = 0; i + 1 < n; ++i)
        if (ok(i) && ok(i + 1)) {
          seg(ax.map(se.x[i]), ay.map(se.y[i]), ax.map(se.x[i + 1]), ay.map(se.y[i + 1]), lw);
          any = true;
        }
    for (std::size_t i = 0; i < n && i < se.yerr.size(); ++i) {
      if (!ok(i) || !std::isfinite(se.yerr[i]) || se.yerr[i] <= 0) continue;
      const double lo = spec.logy && se.y[i] - se.yerr[i] <= 0 ? ay.lo : se.y[i] - se.yerr[i];
      const float px = ax.map(se.x[i]);
      const float pa = ay.map(lo), pb = ay.map(se.y[i] + se.yerr[i]);
      seg(px, pa, px, pb, std::max(1.f, lw * 0.7f));
      for (float pe : {pa, pb}) seg(px - mr, pe, px + mr, pe, std::max(1.f, lw * 0.7f));
    }
    if (marks)
      for (std::size_t i = 0; i < n; ++i) {
        if (!ok(i)) continue;
        const float px = ax.map(se.x[i]), py = ay.map(se.y[i]);
        if (px < left - 0.5f || px > right + 0.5f || py < top - 0.5f || py > bottom + 0.5f) continue;
        marker(c, static_cast<int>(k), px, py, mr, col, th.bg);
        any = true;
      }
  }
  if (!any)
    c.text((left + right) / 2, (top + bottom) / 2, "no data", fs, th.muted, HAlign::Center, VAlign::Middle);

  // Legend (top right inside the axes) for named series.
  std::vector<std::size_t> named;
  for (std::size_t k = 0; k < spec.series.size(); ++k)
    if (!spec.series[k].name.empty()) named.push_back(k);
  if (!named.empty()) {
    float wmax = 0;
    for (std::size_t k : named) wmax = std::max(wmax, c.text_width(spec.series[k].name, fs));
    const float row = fs * 1.45f, sw = fs * 2.2f, pad = fs * 0.6f;
    const float bw = pad * 3 + sw + wmax, bh = pad * 2 + row * static_cast<float>(named.size());
    // The corner (top right, top left, bottom right, bottom left) that hides the fewest points.
    float bx0 = 0, by0 = 0;
    std::size_t best = static_cast<std::size_t>(-1);
    const float m = fs * 0.6f;
    const float cand[4][2] = {{right - m - bw, top + m},
                              {left + m, top + m},
                              {right - m - bw, bottom - m - bh},
                              {left + m, bottom - m - bh}};
    for (const auto& cd : cand) {
      std::size_t hidden = 0;
      for (const Series& se : spec.series)
        for (std::size_t i = 0; i < std::min(se.x.size(), se.y.size()); ++i) {
          if (!usable(se.x[i], spec.logx) || !usable(se.y[i], spec.logy)) continue;
          const float px = ax.map(se.x[i]), py = ay.map(se.y[i]);
          if (px >= cd[0] - m && px <= cd[0] + bw + m && py >= cd[1] - m && py <= cd[1] + bh + m) ++hidden;
        }
      if (hidden < best) {
        best = hidden;
        bx0 = cd[0];
        by0 = cd[1];
      }
    }
    const float bx1 = bx0 + bw;
    c.rect(bx0, by0, bx1, by0 + bh, th.box);
    c.frame(bx0, by0, bx1, by0 + bh, 1, th.grid);
    for (std::size_t j = 0; j < named.size(); ++j) {
      const std::size_t k = named[j];
      const Series& se = spec.series[k];
      const Rgba col = Colormap::tab10().entry(static_cast<int>(k));
      const float cy = by0 + pad + row * (static_cast<float>(j) + 0.5f);
      const float sx0 = bx0 + pad, sx1 = sx0 + sw;
      if (se.style != Series::Style::Markers) c.line(sx0, cy, sx1, cy, lw, col);
      if (se.style == Series::Style::Markers || se.style == Series::Style::LineMarkers)
        marker(c, static_cast<int>(k), (sx0 + sx1) / 2, cy, mr, col, th.bg);
      c.text(sx1 + pad, cy, se.name, fs, th.fg, HAlign::Left, VAlign::Middle);
    }
  }
}

std::string law_text(const Params& p) {
  const std::string name(law_name(p.law));
  switch (p.law) {
    case Law::Crc:
      return name + " (r = " + num_text(p.r_c, 3) + ")";
    case Law::Random:
      return name + " (r from a PDF)";
    case Law::Table:
      return name + " (r(v) measured, " + std::to_string(p.r_table_v.size()) + " rows)";
    case Law::Vdrc:
    case Law::Bizon:
    case Law::McNamaraFalcon:
      return name + " (ε = " + num_text(p.eps, 3) + ", v_c = " + num_text(p.vc(), 3) + " m/s)";
  }
  return name;  // not reached: every law is a case
}

}  // namespace microbed::render::detail
