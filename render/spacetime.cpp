// The space-time plot: every rod's height and the plate against time.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "microbed/render/colormap.hpp"
#include "scene_internal.hpp"

namespace microbed::render {

namespace {

// The plot's geometry: its axes (time across, height up), the plot rectangle and the number of rods.
struct SpaceTimeFrame {
  Axis ax, ay;
  float left = 0, right = 0, top = 0, bottom = 0;
  std::size_t n = 0;  // the most rods in any sample
  bool log_height = false;
  double a0_m = 0;
  double value(double z_m) const { return log_height ? (z_m + a0_m) / kD : z_m / kD; }  // z (m) -> ay
  float row(double z_m) const { return std::clamp(ay.map(value(z_m)), top, bottom); }   // clamped to the plot
};

// The ranges of the axes and the margins; the right one holds the key, its bar and the wider of its
// labels (small panels: fonts have a floor).
SpaceTimeFrame spacetime_frame(Canvas& c, const SpaceTime& st, const SpaceTimeOptions& opt, bool by_v,
                               float s, int fs) {
  SpaceTimeFrame F;
  const Params& p = st.params;
  const double a0_d = p.a0_m() / kD;
  F.log_height = opt.log_height;
  F.a0_m = p.a0_m();
  double zmax = -1e300;
  for (const auto& row : st.z) {
    F.n = std::max(F.n, row.size());
    for (double z : row)
      if (std::isfinite(z)) zmax = std::max(zmax, z / kD);
  }
  if (zmax < -1e299) zmax = 1;
  F.ax.lo = st.t_cycles.front();
  F.ax.hi = st.t_cycles.back();
  if (!(F.ax.hi > F.ax.lo)) F.ax.hi = F.ax.lo + 1;
  if (opt.log_height) {
    F.ay.kind = Axis::Kind::Symlog;
    F.ay.lo = -0.5;
    F.ay.hi = opt.z_top_d > 0 ? opt.z_top_d : nice_ceil(zmax + a0_d + 1.0);
  } else {
    F.ay.lo = -a0_d - 1.0;
    F.ay.hi = opt.z_top_d > 0 ? opt.z_top_d : F.ay.lo + nice_ceil(zmax + 1.5 - F.ay.lo);
  }
  const float key_w = std::max(18.f, 40 * s) + std::max(6.f, 18 * s) + 5 * s +
                      std::max(c.text_width(by_v ? "-0.00" : std::to_string(F.n) + " (top)", fs),
                               c.text_width(by_v ? "v (m/s)" : "1 (bottom)", fs)) +
                      6;
  F.left = std::round(std::max(40.f, 100 * s));
  F.right = std::round(opt.width - std::max({60.f, 150 * s, key_w}));
  F.top = std::round(std::max(20.f, 56 * s));
  F.bottom = std::round(opt.height - std::max(28.f, 70 * s));
  F.ax.p0 = F.left;
  F.ax.p1 = F.right;
  F.ay.p0 = F.bottom;
  F.ay.p1 = F.top;
  return F;
}

// The title, or for a comparison panel the law in its colour, then the shared parameters.
void draw_spacetime_title(Canvas& c, const SpaceTime& st, const SpaceTimeOptions& opt,
                          const SpaceTimeFrame& F, const detail::Theme& th, float s, int fs) {
  const Params& p = st.params;
  char buf[256];
  if (opt.label.empty()) {
    std::snprintf(buf, sizeof buf, "Space-time: N = %zu, Γ = %s, g = %s g₀, law %s, t = %s … %s cycles", F.n,
                  num_text(p.gamma, 4).c_str(), sci_text(p.g_scale, 3).c_str(),
                  std::string(law_name(p.law)).c_str(), num_text(F.ax.lo, 6).c_str(),
                  num_text(F.ax.hi, 6).c_str());
    c.text(F.left, std::max(10.f, 28 * s), buf, static_cast<int>(fs * 1.2f), th.fg, HAlign::Left,
           VAlign::Middle);
  } else {  // a comparison panel: the law in its colour, then the shared parameters
    const Rgba lc = rgb8((opt.label_rgb >> 16) & 255, (opt.label_rgb >> 8) & 255, opt.label_rgb & 255);
    const float ty = std::max(10.f, 28 * s);
    const float w =
        c.text(F.left, ty, opt.label, static_cast<int>(fs * 1.3f), lc, HAlign::Left, VAlign::Middle);
    std::snprintf(buf, sizeof buf, "   %s   N = %zu, Γ = %s, g = %s g₀, t = %s … %s cycles",
                  detail::law_text(p).c_str(), F.n, num_text(p.gamma, 4).c_str(),
                  sci_text(p.g_scale, 3).c_str(), num_text(F.ax.lo, 6).c_str(), num_text(F.ax.hi, 6).c_str());
    c.text(F.left + w, ty, buf, fs, th.fg, HAlign::Left, VAlign::Middle);
  }
}

// The plate's path, every `stride`-th sample: (time, height) pixels clamped to the plot.
std::vector<std::pair<float, float>> plate_points(const SpaceTime& st, const SpaceTimeFrame& F,
                                                  std::size_t stride) {
  std::vector<std::pair<float, float>> pts;
  for (std::size_t k = 0; k < st.t_cycles.size(); k += stride)
    pts.emplace_back(F.ax.map(st.t_cycles[k]), F.row(st.plate_z[k]));
  return pts;
}

// The plate: filled from its surface down to the axis.
void draw_spacetime_plate_fill(Canvas& c, const SpaceTime& st, const SpaceTimeFrame& F, std::size_t stride) {
  const Rgba plate_fill = rgb8(95, 100, 110, 0.85f);
  const std::vector<std::pair<float, float>> pts = plate_points(st, F, stride);
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const auto [x0, y0] = pts[k];
    const auto [x1, y1] = pts[k + 1];
    c.triangle(x0, y0, x1, y1, x1, F.bottom, plate_fill);
    c.triangle(x0, y0, x1, F.bottom, x0, F.bottom, plate_fill);
  }
}

// Each rod's height against time: a line in its shade of the rod gradient, or coloured by velocity.
void draw_spacetime_rods(Canvas& c, const SpaceTime& st, const SpaceTimeFrame& F, std::size_t stride,
                         bool by_v, double vmax, float s) {
  const std::size_t T = st.t_cycles.size(), n = F.n;
  const float lw = std::max(1.f, 1.7f * s);
  std::vector<std::pair<float, float>> pts;
  for (std::size_t i = 0; i < n; ++i) {
    pts.clear();
    std::vector<Rgba> cols;
    for (std::size_t k = 0; k < T; k += stride) {
      if (i >= st.z[k].size() || !std::isfinite(st.z[k][i])) continue;
      pts.emplace_back(F.ax.map(st.t_cycles[k]), F.row(st.z[k][i]));
      if (by_v) cols.push_back(velocity_colour(i < st.v[k].size() ? st.v[k][i] : 0.0, vmax));
    }
    const Rgba col = Colormap::viridis().at(
        n > 1 ? 0.22 + 0.78 * static_cast<double>(i) / static_cast<double>(n - 1) : 0.6);
    c.polyline(pts, lw, col, cols);
  }
}

// Key in the right margin: a colour bar for velocity, or the rod gradient.
void draw_spacetime_key(Canvas& c, const SpaceTimeFrame& F, const detail::Theme& th, bool by_v, double vmax,
                        float s, int fs) {
  const float kx0 = F.right + std::max(18.f, 40 * s), kx1 = kx0 + std::max(6.f, 18 * s);
  const float ky0 = F.top + 2 * fs, ky1 = F.bottom;
  for (float y = ky0; y < ky1; y += 1) {
    const double f = 1.0 - (y + 0.5 - ky0) / (ky1 - ky0);
    c.rect(kx0, y, kx1, y + 1, by_v ? Colormap::coolwarm().at(f) : Colormap::viridis().at(0.22 + 0.78 * f));
  }
  c.frame(kx0 - 1, ky0 - 1, kx1 + 1, ky1 + 1, 1, th.axis);
  if (by_v) {
    c.text((kx0 + kx1) / 2, ky0 - 0.8f * fs, "v (m/s)", fs, th.fg, HAlign::Center);
    const Ticks vt = linear_ticks(-vmax, vmax, 4);
    for (std::size_t k = 0; k < vt.major.size(); ++k) {
      const float py = std::round(static_cast<float>(ky1 - (0.5 + 0.5 * vt.major[k] / vmax) * (ky1 - ky0)));
      c.text(kx1 + 5 * s, py, vt.labels[k], fs, th.fg, HAlign::Left, VAlign::Middle);
    }
  } else {
    // Rods are numbered from 0 at the bottom, as in the exports and everywhere else.
    c.text((kx0 + kx1) / 2, ky0 - 0.8f * fs, "rod", fs, th.fg, HAlign::Center);
    c.text(kx1 + 5 * s, ky0 + fs * 0.5f, std::to_string(F.n - 1) + " (top)", fs, th.fg, HAlign::Left,
           VAlign::Middle);
    c.text(kx1 + 5 * s, ky1 - fs * 0.5f, "0 (bottom)", fs, th.fg, HAlign::Left, VAlign::Middle);
  }
}

}  // namespace

void Renderer::spacetime(const SpaceTime& st, const SpaceTimeOptions& opt, Image& out) {
  check_size(opt.width, opt.height, "space-time size");
  const std::size_t T = st.t_cycles.size();
  if (T < 2) throw std::runtime_error("space-time plot: need at least two time samples");
  if (st.z.size() != T || st.plate_z.size() != T)
    throw std::runtime_error("space-time plot: t_cycles, plate_z and z must have the same length");
  const bool by_v = opt.colour_by_velocity && st.v.size() == T;
  const detail::Theme th = detail::dark_theme();
  const float s = std::min(opt.width / 1280.f, opt.height / 720.f);
  const int fs = std::max(9, static_cast<int>(std::lround(15 * s)));
  Canvas& c = canvas_;
  c.begin(opt.width, opt.height, th.bg, 4);
  const SpaceTimeFrame F = spacetime_frame(c, st, opt, by_v, s, fs);
  c.rect(F.left, F.top, F.right, F.bottom, th.bg2);
  draw_spacetime_title(c, st, opt, F, th, s, fs);

  // Decimate to about two samples per pixel column.
  const std::size_t stride = std::max<std::size_t>(1, T / static_cast<std::size_t>(2 * (F.right - F.left)));
  const double vmax = colour_vmax(st.params, FrameOptions{});
  draw_spacetime_plate_fill(c, st, F, stride);
  draw_spacetime_rods(c, st, F, stride, by_v, vmax, s);
  // The plate's surface line on top.
  c.polyline(plate_points(st, F, stride), std::max(1.f, 1.5f * s), rgb8(205, 210, 218));
  detail::draw_axes(c, F.ax, F.ay, th, fs, s, false, "t (plate cycles)",
                    opt.log_height ? "(z + A₀) / d   (log₁₀(1 + h/d))" : "z / d");
  draw_spacetime_key(c, F, th, by_v, vmax, s, fs);
  c.finish(out);
}

}  // namespace microbed::render
