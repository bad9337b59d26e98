// Heat maps: cells on (log) axes, colour bar or categorical legend, contour lines, hatching. See heatmap.hpp.
#include "microbed/render/heatmap.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "microbed/render/colormap.hpp"
#include "scene_internal.hpp"

namespace microbed::render {

std::vector<double> cell_edges(const std::vector<double>& c, bool log) {
  std::vector<double> e;
  if (c.empty()) return e;
  auto f = [log](double v) { return log ? std::log10(v) : v; };
  auto inv = [log](double u) { return log ? std::pow(10.0, u) : u; };
  if (c.size() == 1) {
    const double u = f(c[0]);
    return {inv(u - 0.5), inv(u + 0.5)};
  }
  e.push_back(inv(f(c[0]) - 0.5 * (f(c[1]) - f(c[0]))));
  for (std::size_t i = 0; i + 1 < c.size(); ++i) e.push_back(inv(0.5 * (f(c[i]) + f(c[i + 1]))));
  const std::size_t n = c.size();
  e.push_back(inv(f(c[n - 1]) + 0.5 * (f(c[n - 1]) - f(c[n - 2]))));
  return e;
}

namespace {

void check_spec(const HeatmapSpec& s) {
  if (s.x.empty() || s.y.empty()) throw BadArgument("heat map: needs at least one x and one y value");
  for (const auto* v : {&s.x, &s.y}) {
    const bool log = v == &s.x ? s.logx : s.logy;
    for (std::size_t i = 0; i < v->size(); ++i) {
      if (!std::isfinite((*v)[i]) || (log && !((*v)[i] > 0)))
        throw BadArgument("heat map: cell centres must be finite (and > 0 on a log axis)");
      if (i > 0 && !((*v)[i] > (*v)[i - 1]))
        throw BadArgument("heat map: cell centres must be strictly increasing");
    }
  }
  if (s.panels.empty()) throw BadArgument("heat map: needs at least one panel");
  for (const auto& p : s.panels) {
    if (p.z.size() != s.x.size() * s.y.size())
      throw BadArgument("heat map: a panel's z must have x.size() * y.size() values");
    if (!p.flagged.empty() && p.flagged.size() != p.z.size())
      throw BadArgument("heat map: a panel's flags must be empty or as many as its values");
  }
}

bool any_title(const HeatmapSpec& s) {
  for (const auto& p : s.panels)
    if (!p.title.empty()) return true;
  return false;
}

float luminance(Rgba c) {
  return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b;
}

}  // namespace

HeatmapLayout heatmap_layout(const HeatmapSpec& spec) {
  check_spec(spec);
  HeatmapLayout L;
  const int k = static_cast<int>(spec.panels.size());
  L.width = spec.width > 0 ? spec.width : 300 + 780 * k;
  L.height = spec.height;
  check_size(L.width, L.height, "heat map size");
  L.s = std::min(L.height / 760.f, L.width / static_cast<float>(300 + 780 * k));
  L.fs = std::max(9, static_cast<int>(std::lround(16 * L.s)));
  const float fs = static_cast<float>(L.fs), s = L.s;
  const float top = std::round((spec.title.empty() ? fs : 2.6f * fs) + (any_title(spec) ? 1.6f * fs : 0.f));
  const float bottom = std::round(L.height - 4.4f * fs);
  const float left0 = std::round(6.8f * fs);
  const float right_block = std::round(30 * s + 22 * s + 5 * s + 6.5f * fs);
  const float gap = std::round(6.8f * fs);
  const float avail = L.width - left0 - right_block - fs;
  const float pw = std::floor((avail - (k - 1) * gap) / k);
  if (pw < 20 || bottom - top < 20) throw BadArgument("heat map: the picture is too small for its panels");
  const std::vector<double> xe = cell_edges(spec.x, spec.logx), ye = cell_edges(spec.y, spec.logy);
  L.y.kind = spec.logy ? Axis::Kind::Log : Axis::Kind::Linear;
  L.y.lo = ye.front();
  L.y.hi = ye.back();
  L.y.p0 = bottom;
  L.y.p1 = top;
  for (double e : ye) L.y_edges.push_back(std::round(L.y.map(e)));
  for (int i = 0; i < k; ++i) {
    Axis ax;
    ax.kind = spec.logx ? Axis::Kind::Log : Axis::Kind::Linear;
    ax.lo = xe.front();
    ax.hi = xe.back();
    ax.p0 = left0 + i * (pw + gap);
    ax.p1 = ax.p0 + pw;
    L.x.push_back(ax);
    std::vector<float> px;
    for (double e : xe) px.push_back(std::round(ax.map(e)));
    L.x_edges.push_back(px);
  }
  L.bar_x0 = std::round(L.x.back().p1 + 30 * s);
  L.bar_x1 = L.bar_x0 + std::round(std::max(8.f, 22 * s));
  L.bar_y0 = top;
  L.bar_y1 = bottom;
  return L;
}

double HeatmapScale::fraction(double v) const {
  if (!std::isfinite(v)) return NAN;
  switch (kind) {
    case HeatmapSpec::Scale::Categorical:
      return categories > 1 ? v / (categories - 1) : 0;
    case HeatmapSpec::Scale::Diverging: {
      if (!(v > 0)) return NAN;
      const double m = std::log(hi / centre);
      return 0.5 + 0.5 * std::log(v / centre) / m;
    }
    case HeatmapSpec::Scale::Sequential:
      if (log) return v > 0 ? std::log(v / lo) / std::log(hi / lo) : NAN;
      return (v - lo) / (hi - lo);
  }
  return NAN;
}

Rgba HeatmapScale::colour(double v) const {
  if (kind == HeatmapSpec::Scale::Categorical) {
    if (!std::isfinite(v) || v < 0 || v >= categories) return no_data();
    return Colormap::tab10().entry(static_cast<int>(v));
  }
  const double f = fraction(v);
  if (!std::isfinite(f)) return no_data();
  return kind == HeatmapSpec::Scale::Diverging ? Colormap::coolwarm().at(f) : Colormap::viridis().at(f);
}

HeatmapScale heatmap_scale(const HeatmapSpec& spec) {
  HeatmapScale sc;
  sc.kind = spec.scale;
  sc.centre = spec.centre > 0 && std::isfinite(spec.centre) ? spec.centre : 1;
  sc.categories = static_cast<int>(spec.categories.size());
  sc.log = spec.scale == HeatmapSpec::Scale::Diverging ||
           (spec.scale == HeatmapSpec::Scale::Sequential && spec.log_z);
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& p : spec.panels)
    for (double v : p.z)
      if (std::isfinite(v) && (!sc.log || v > 0)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (std::isfinite(spec.z_lo)) lo = spec.z_lo;
  if (std::isfinite(spec.z_hi)) hi = spec.z_hi;
  if (spec.scale == HeatmapSpec::Scale::Categorical) {
    sc.lo = 0;
    sc.hi = std::max(0, sc.categories - 1);
    return sc;
  }
  if (!std::isfinite(lo) || !std::isfinite(hi)) {  // no data
    lo = sc.log ? 0.5 : 0;
    hi = sc.log ? 2 : 1;
  }
  if (spec.scale == HeatmapSpec::Scale::Diverging) {
    // Symmetric about the centre on a log scale: ratios r and 1/r get opposite colours of equal strength.
    double m = std::max(std::fabs(std::log(lo / sc.centre)), std::fabs(std::log(hi / sc.centre)));
    m = std::max(m, std::log(1.1));
    sc.lo = sc.centre * std::exp(-m);
    sc.hi = sc.centre * std::exp(m);
    return sc;
  }
  if (!(hi > lo)) {
    if (sc.log)
      lo /= 1.1, hi *= 1.1;
    else if (lo == 0)
      lo = -1, hi = 1;
    else
      lo -= 0.1 * std::fabs(lo), hi += 0.1 * std::fabs(hi);
  }
  sc.lo = lo;
  sc.hi = hi;
  return sc;
}

std::vector<ContourSegment> contour_segments(const std::vector<double>& x, const std::vector<double>& y,
                                             const std::vector<double>& z, double level, bool logx,
                                             bool logy) {
  std::vector<ContourSegment> out;
  const std::size_t nx = x.size(), ny = y.size();
  if (nx < 2 || ny < 2 || z.size() != nx * ny || !std::isfinite(level)) return out;
  auto ux = [&](std::size_t i) { return logx ? std::log10(x[i]) : x[i]; };
  auto uy = [&](std::size_t j) { return logy ? std::log10(y[j]) : y[j]; };
  auto back_x = [&](double u) { return logx ? std::pow(10.0, u) : u; };
  auto back_y = [&](double u) { return logy ? std::pow(10.0, u) : u; };
  for (std::size_t j = 0; j + 1 < ny; ++j)
    for (std::size_t i = 0; i + 1 < nx; ++i) {
      // Corners counter-clockwise from bottom left: (i,j), (i+1,j), (i+1,j+1), (i,j+1).
      const double v[4] = {z[j * nx + i], z[j * nx + i + 1], z[(j + 1) * nx + i + 1], z[(j + 1) * nx + i]};
      const double cx[4] = {ux(i), ux(i + 1), ux(i + 1), ux(i)};
      const double cy[4] = {uy(j), uy(j), uy(j + 1), uy(j + 1)};
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]) || !std::isfinite(v[3]))
        continue;
      int code = 0;
      for (int c = 0; c < 4; ++c)
        if (v[c] >= level) code |= 1 << c;
      if (code == 0 || code == 15) continue;
      // Crossing point on edge e (from corner e to corner e+1).
      auto cross = [&](int e, double& px, double& py) {
        const int a = e, b = (e + 1) % 4;
        const double t = (level - v[a]) / (v[b] - v[a]);
        px = cx[a] + t * (cx[b] - cx[a]);
        py = cy[a] + t * (cy[b] - cy[a]);
      };
      // Edges whose ends are on different sides.
      std::vector<int> edges;
      for (int e = 0; e < 4; ++e) {
        const bool a = (code >> e) & 1, b = (code >> ((e + 1) % 4)) & 1;
        if (a != b) edges.push_back(e);
      }
      auto emit = [&](int e0, int e1) {
        double x0, y0, x1, y1;
        cross(e0, x0, y0);
        cross(e1, x1, y1);
        out.push_back({back_x(x0), back_y(y0), back_x(x1), back_y(y1)});
      };
      if (edges.size() == 2) {
        emit(edges[0], edges[1]);
      } else if (edges.size() == 4) {
        // Saddle: corners 0 and 2 on one side, 1 and 3 on the other. If the centre is on corner 0's side
        // the high (or low) corners 0, 2 connect through the middle: cut off corners 1 and 3.
        const double mid = 0.25 * (v[0] + v[1] + v[2] + v[3]);
        const bool c0 = code & 1, centre = mid >= level;
        if (centre == c0) {
          emit(0, 1);  // around corner 1
          emit(2, 3);  // around corner 3
        } else {
          emit(3, 0);  // around corner 0
          emit(1, 2);  // around corner 2
        }
      }
    }
  return out;
}

namespace {

// Whether every cell value, written at font size vfs, fits in the narrowest cell.
bool cell_values_fit(Canvas& c, const HeatmapSpec& spec, const HeatmapLayout& L, int vfs) {
  const std::size_t nx = spec.x.size(), ny = spec.y.size();
  float min_w = 1e9f, min_h = 1e9f, max_t = 0;
  for (std::size_t i = 0; i < nx; ++i) min_w = std::min(min_w, L.x_edges[0][i + 1] - L.x_edges[0][i]);
  for (std::size_t j = 0; j < ny; ++j) min_h = std::min(min_h, L.y_edges[j] - L.y_edges[j + 1]);
  for (const auto& p : spec.panels)
    for (double v : p.z)
      if (std::isfinite(v)) max_t = std::max(max_t, c.text_width(num_text(v, 3), vfs));
  return max_t + 6 * L.s < min_w && vfs * 1.4f < min_h;
}

// Hatching of a rectangle: lines of slope -1 (lower left to upper right in the picture), clipped.
void hatch(Canvas& c, float s, float x0, float y0, float x1, float y1, Rgba col) {
  const float hatch_gap = std::max(4.f, std::round(8 * s)), hatch_w = std::max(1.f, 1.3f * s);
  for (float t = x0 - (y1 - y0); t < x1; t += hatch_gap) {
    float ax = t, ay = y1, bx = t + (y1 - y0), by = y0;
    if (detail::clip_segment(ax, ay, bx, by, x0, y0, x1, y1)) c.line(ax, ay, bx, by, hatch_w, col);
  }
}

// What the cells of the panels drew that needs a legend entry.
struct CellMarks {
  bool flagged = false, no_data = false;
};

// Panel k's cells: their colours, the hatching of flagged cells and (when `values`) each value as text.
CellMarks draw_heatmap_cells(Canvas& c, const HeatmapSpec& spec, const HeatmapLayout& L,
                             const HeatmapScale& sc, std::size_t k, bool values, int vfs) {
  const float s = L.s;
  const std::size_t nx = spec.x.size(), ny = spec.y.size();
  const auto& p = spec.panels[k];
  const auto& xe = L.x_edges[k];
  CellMarks marks;
  for (std::size_t j = 0; j < ny; ++j)
    for (std::size_t i = 0; i < nx; ++i) {
      const double v = p.z[j * nx + i];
      const Rgba col = sc.colour(v);
      if (!std::isfinite(v) || (sc.log && !(v > 0))) marks.no_data = true;
      const float x0 = xe[i], x1 = xe[i + 1], y0 = L.y_edges[j + 1], y1 = L.y_edges[j];
      c.rect(x0, y0, x1, y1, col);
      const bool dark = luminance(col) < 0.45f;
      if (!p.flagged.empty() && p.flagged[j * nx + i]) {
        marks.flagged = true;
        hatch(c, s, x0, y0, x1, y1, dark ? rgb8(255, 255, 255, 0.7f) : rgb8(0, 0, 0, 0.55f));
      }
      if (values && std::isfinite(v)) {
        const Rgba tc = dark ? rgb8(255, 255, 255) : rgb8(0, 0, 0);
        // A small box behind the text keeps it readable over the hatching.
        if (!p.flagged.empty() && p.flagged[j * nx + i]) {
          const float w = c.text_width(num_text(v, 3), vfs);
          c.rect((x0 + x1 - w) / 2 - 2 * s, (y0 + y1) / 2 - 0.6f * vfs, (x0 + x1 + w) / 2 + 2 * s,
                 (y0 + y1) / 2 + 0.6f * vfs, col.with_alpha(0.85f));
        }
        c.text((x0 + x1) / 2, (y0 + y1) / 2, num_text(v, 3), vfs, tc, HAlign::Center, VAlign::Middle);
      }
    }
  return marks;
}

// Panel k's contour lines, and each level's label at its longest segment.
void draw_heatmap_contours(Canvas& c, const HeatmapSpec& spec, const HeatmapLayout& L, std::size_t k,
                           int vfs) {
  const float s = L.s;
  const Axis& ax = L.x[k];
  const float cw = std::max(1.5f, 2.4f * s);
  for (double level : spec.contours) {
    const auto segs = contour_segments(spec.x, spec.y, spec.panels[k].z, level, spec.logx, spec.logy);
    float best = -1, lx = 0, ly = 0;
    for (const auto& sg : segs) {
      const float a = ax.map(sg.x0), b = L.y.map(sg.y0), e = ax.map(sg.x1), f = L.y.map(sg.y1);
      c.line(a, b, e, f, cw, rgb8(0, 0, 0));
      const float len = std::hypot(e - a, f - b);
      if (len > best) best = len, lx = (a + e) / 2, ly = (b + f) / 2;
    }
    if (best > 0 && spec.contour_labels) {
      const std::string t = num_text(level, 3);
      const float w = c.text_width(t, vfs);
      c.rect(lx - w / 2 - 2 * s, ly - 0.65f * vfs, lx + w / 2 + 2 * s, ly + 0.65f * vfs,
             rgb8(255, 255, 255, 0.9f));
      c.text(lx, ly, t, vfs, rgb8(0, 0, 0), HAlign::Center, VAlign::Middle);
    }
  }
}

// The categories' legend (a swatch and name each, and "no data" when a cell had none) in place of a bar.
void draw_heatmap_legend(Canvas& c, const HeatmapSpec& spec, const HeatmapLayout& L, const HeatmapScale& sc,
                         const detail::Theme& th, bool no_data) {
  const int fs = L.fs;
  const float bx0 = L.bar_x0;
  float y = L.bar_y0;
  const float sw = std::round(1.1f * fs), row = std::round(1.6f * fs);
  c.text(bx0, y, spec.zlabel, fs, th.fg, HAlign::Left, VAlign::Top);
  y += row;
  for (std::size_t i = 0; i < spec.categories.size(); ++i, y += row) {
    c.rect(bx0, y, bx0 + sw, y + sw, sc.colour(static_cast<double>(i)));
    c.frame(bx0, y, bx0 + sw, y + sw, 1, th.axis);
    c.text(bx0 + sw + 0.5f * fs, y + sw / 2, spec.categories[i], fs, th.fg, HAlign::Left, VAlign::Middle);
  }
  if (no_data) {
    c.rect(bx0, y, bx0 + sw, y + sw, HeatmapScale::no_data());
    c.frame(bx0, y, bx0 + sw, y + sw, 1, th.axis);
    c.text(bx0 + sw + 0.5f * fs, y + sw / 2, "no data", fs, th.fg, HAlign::Left, VAlign::Middle);
  }
}

// The colour bar with ticks, the contour levels and its title (units), and a "no data" swatch below it.
void draw_heatmap_colour_bar(Canvas& c, const HeatmapSpec& spec, const HeatmapLayout& L,
                             const HeatmapScale& sc, const detail::Theme& th, int vfs, bool no_data) {
  const float s = L.s;
  const int fs = L.fs;
  const float bx0 = L.bar_x0, bx1 = L.bar_x1, by0 = L.bar_y0, by1 = L.bar_y1;
  const bool div = spec.scale == HeatmapSpec::Scale::Diverging;
  for (float y = by0; y < by1; y += 1) {
    const double f = 1.0 - (y + 0.5 - by0) / (by1 - by0);
    c.rect(bx0, y, bx1, y + 1, div ? Colormap::coolwarm().at(f) : Colormap::viridis().at(f));
  }
  c.frame(bx0 - 1, by0 - 1, bx1 + 1, by1 + 1, 1, th.axis);
  Axis ba;
  ba.kind = sc.log ? Axis::Kind::Log : Axis::Kind::Linear;
  ba.lo = sc.lo;
  ba.hi = sc.hi;
  ba.p0 = by1;
  ba.p1 = by0;
  const Ticks t = ba.ticks(std::max(3, static_cast<int>((by1 - by0) / (fs * 3.0f))));
  float wmax = 0;
  for (std::size_t i = 0; i < t.major.size(); ++i) {
    const float py = std::round(ba.map(t.major[i]));
    if (py < by0 - 0.5f || py > by1 + 0.5f) continue;
    c.rect(bx1, py, bx1 + std::max(3.f, 5 * s), py + 1, th.axis);
    wmax = std::max(wmax, c.text(bx1 + 7 * s, py, t.labels[i], fs, th.fg, HAlign::Left, VAlign::Middle));
  }
  for (double level : spec.contours) {  // the contour levels on the bar
    const double f = sc.fraction(level);
    if (!(f >= 0 && f <= 1)) continue;
    const float py = std::round(by1 - static_cast<float>(f) * (by1 - by0));
    c.rect(bx0, py - 1, bx1, py + 1, rgb8(0, 0, 0));
  }
  c.text(bx1 + 7 * s + wmax + 0.5f * fs, (by0 + by1) / 2, spec.zlabel, fs, th.fg, HAlign::Center, VAlign::Top,
         90);
  if (no_data) {
    const float sw = std::round(1.1f * fs);
    c.rect(bx0, by1 + 0.6f * fs, bx0 + sw, by1 + 0.6f * fs + sw, HeatmapScale::no_data());
    c.text(bx0 + sw + 0.4f * fs, by1 + 0.6f * fs + sw / 2, "no data", vfs, th.fg, HAlign::Left,
           VAlign::Middle);
  }
}

// The hatching's legend, bottom right.
void draw_hatch_legend(Canvas& c, const HeatmapSpec& spec, const HeatmapLayout& L, const detail::Theme& th,
                       int vfs) {
  const int fs = L.fs;
  const float sw = std::round(1.4f * fs);
  const float w = c.text_width(spec.flag_label, vfs);
  const float x1 = L.width - 0.6f * fs, y1 = L.height - 0.5f * fs;
  const float x0 = x1 - w - sw - 0.5f * fs;
  c.rect(x0, y1 - sw, x0 + sw, y1, rgb8(235, 235, 235));
  hatch(c, L.s, x0, y1 - sw, x0 + sw, y1, rgb8(0, 0, 0, 0.55f));
  c.frame(x0, y1 - sw, x0 + sw, y1, 1, th.axis);
  c.text(x0 + sw + 0.5f * fs, y1 - sw / 2, spec.flag_label, vfs, th.fg, HAlign::Left, VAlign::Middle);
}

}  // namespace

void render_heatmap(const HeatmapSpec& spec, Image& out) {
  const HeatmapLayout L = heatmap_layout(spec);
  const HeatmapScale sc = heatmap_scale(spec);
  const detail::Theme th = detail::light_theme();
  Canvas& c = thread_renderer().canvas();
  const int fs = L.fs;
  c.begin(L.width, L.height, th.bg, 4);
  if (!spec.title.empty())
    c.text(L.width / 2.f, std::round(0.7f * fs), spec.title, static_cast<int>(std::lround(fs * 1.2f)), th.fg,
           HAlign::Center, VAlign::Top);

  // Cell values as text: only when every value fits in the narrowest cell.
  const int vfs = std::max(8, static_cast<int>(std::lround(fs * 0.75f)));
  const bool values =
      spec.cell_values && spec.scale != HeatmapSpec::Scale::Categorical && cell_values_fit(c, spec, L, vfs);
  CellMarks marks;
  for (std::size_t k = 0; k < spec.panels.size(); ++k) {
    const Axis& ax = L.x[k];
    const std::string& title = spec.panels[k].title;
    if (!title.empty())
      c.text((ax.p0 + ax.p1) / 2, L.y.p1 - 0.5f * fs, title, fs, th.fg, HAlign::Center, VAlign::Bottom);
    const CellMarks m = draw_heatmap_cells(c, spec, L, sc, k, values, vfs);
    marks.flagged = marks.flagged || m.flagged;
    marks.no_data = marks.no_data || m.no_data;
    draw_heatmap_contours(c, spec, L, k, vfs);
    detail::draw_axes(c, ax, L.y, th, fs, L.s, false, spec.xlabel, k == 0 ? spec.ylabel : std::string());
  }

  // Colour bar with ticks and its title (units), or the categories' legend; the hatching's legend.
  if (spec.scale == HeatmapSpec::Scale::Categorical)
    draw_heatmap_legend(c, spec, L, sc, th, marks.no_data);
  else
    draw_heatmap_colour_bar(c, spec, L, sc, th, vfs, marks.no_data);
  if (marks.flagged) draw_hatch_legend(c, spec, L, th, vfs);
  c.finish(out);
}

void write_heatmap_png(const HeatmapSpec& spec, const std::string& path) {
  Image img;
  render_heatmap(spec, img);
  TextChunks t = spec.text;
  t.emplace("Software", std::string("microbed ") + MICROBED_VERSION);
  if (!spec.title.empty()) t.emplace("Title", spec.title);
  write_png(img, path, t, PngOptions{6, false});
}

}  // namespace microbed::render
