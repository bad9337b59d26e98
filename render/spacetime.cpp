// The space-time plot: every rod's height and the plate against time.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "microbed/render/colormap.hpp"
#include "scene_internal.hpp"

namespace microbed::render {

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
  const Params& p = st.params;
  const double a0_d = p.a0_m() / kD;
  Canvas& c = canvas_;
  c.begin(opt.width, opt.height, th.bg, 4);

  // Ranges.
  double zmax = -1e300;
  std::size_t n = 0;
  for (const auto& row : st.z) {
    n = std::max(n, row.size());
    for (double z : row)
      if (std::isfinite(z)) zmax = std::max(zmax, z / kD);
  }
  if (zmax < -1e299) zmax = 1;
  Axis ax, ay;
  ax.lo = st.t_cycles.front();
  ax.hi = st.t_cycles.back();
  if (!(ax.hi > ax.lo)) ax.hi = ax.lo + 1;
  auto value = [&](double z_m) { return opt.log_height ? (z_m + p.a0_m()) / kD : z_m / kD; };
  if (opt.log_height) {
    ay.kind = Axis::Kind::Symlog;
    ay.lo = -0.5;
    ay.hi = opt.z_top_d > 0 ? opt.z_top_d : nice_ceil(zmax + a0_d + 1.0);
  } else {
    ay.lo = -a0_d - 1.0;
    ay.hi = opt.z_top_d > 0 ? opt.z_top_d : ay.lo + nice_ceil(zmax + 1.5 - ay.lo);
  }
  // The right margin holds the key: its bar and the wider of its labels (small panels: fonts have a floor).
  const float key_w = std::max(18.f, 40 * s) + std::max(6.f, 18 * s) + 5 * s +
                      std::max(c.text_width(by_v ? "-0.00" : std::to_string(n) + " (top)", fs),
                               c.text_width(by_v ? "v (m/s)" : "1 (bottom)", fs)) + 6;
  const float left = std::round(std::max(40.f, 100 * s)), right = std::round(opt.width - std::max({60.f, 150 * s, key_w}));
  const float top = std::round(std::max(20.f, 56 * s)), bottom = std::round(opt.height - std::max(28.f, 70 * s));
  ax.p0 = left;
  ax.p1 = right;
  ay.p0 = bottom;
  ay.p1 = top;
  c.rect(left, top, right, bottom, th.bg2);

  // Title.
  char buf[256];
  if (opt.label.empty()) {
    std::snprintf(buf, sizeof buf, "Space-time: N = %zu, Γ = %s, g = %s g₀, law %s, t = %s … %s cycles", n,
                  num_text(p.gamma, 4).c_str(), sci_text(p.g_scale, 3).c_str(), std::string(law_name(p.law)).c_str(),
                  num_text(ax.lo, 6).c_str(), num_text(ax.hi, 6).c_str());
    c.text(left, std::max(10.f, 28 * s), buf, static_cast<int>(fs * 1.2f), th.fg, HAlign::Left, VAlign::Middle);
  } else {  // a comparison panel: the law in its colour, then the shared parameters
    const Rgba lc = rgb8((opt.label_rgb >> 16) & 255, (opt.label_rgb >> 8) & 255, opt.label_rgb & 255);
    const float ty = std::max(10.f, 28 * s);
    const float w = c.text(left, ty, opt.label, static_cast<int>(fs * 1.3f), lc, HAlign::Left, VAlign::Middle);
    std::snprintf(buf, sizeof buf, "   %s   N = %zu, Γ = %s, g = %s g₀, t = %s … %s cycles", detail::law_text(p).c_str(),
                  n, num_text(p.gamma, 4).c_str(), sci_text(p.g_scale, 3).c_str(), num_text(ax.lo, 6).c_str(),
                  num_text(ax.hi, 6).c_str());
    c.text(left + w, ty, buf, fs, th.fg, HAlign::Left, VAlign::Middle);
  }

  // Decimate to about two samples per pixel column.
  const std::size_t stride = std::max<std::size_t>(1, T / static_cast<std::size_t>(2 * (right - left)));

  // The plate: filled from its surface down to the axis.
  const Rgba plate_top = rgb8(205, 210, 218), plate_fill = rgb8(95, 100, 110, 0.85f);
  std::vector<std::pair<float, float>> pts;
  for (std::size_t k = 0; k < T; k += stride)
    pts.emplace_back(ax.map(st.t_cycles[k]), std::clamp(ay.map(value(st.plate_z[k])), top, bottom));
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const auto [x0, y0] = pts[k];
    const auto [x1, y1] = pts[k + 1];
    c.triangle(x0, y0, x1, y1, x1, bottom, plate_fill);
    c.triangle(x0, y0, x1, bottom, x0, bottom, plate_fill);
  }

  // Rods.
  const float lw = std::max(1.f, 1.7f * s);
  const double vmax = colour_vmax(p, FrameOptions{});
  for (std::size_t i = 0; i < n; ++i) {
    pts.clear();
    std::vector<Rgba> cols;
    for (std::size_t k = 0; k < T; k += stride) {
      if (i >= st.z[k].size() || !std::isfinite(st.z[k][i])) continue;
      pts.emplace_back(ax.map(st.t_cycles[k]), std::clamp(ay.map(value(st.z[k][i])), top, bottom));
      if (by_v) cols.push_back(velocity_colour(i < st.v[k].size() ? st.v[k][i] : 0.0, vmax));
    }
    const Rgba col = Colormap::viridis().at(n > 1 ? 0.22 + 0.78 * static_cast<double>(i) / static_cast<double>(n - 1) : 0.6);
    c.polyline(pts, lw, col, cols);
  }
  // The plate's surface line on top.
  pts.clear();
  for (std::size_t k = 0; k < T; k += stride)
    pts.emplace_back(ax.map(st.t_cycles[k]), std::clamp(ay.map(value(st.plate_z[k])), top, bottom));
  c.polyline(pts, std::max(1.f, 1.5f * s), plate_top);

  detail::draw_axes(c, ax, ay, th, fs, s, false, "t (plate cycles)",
                    opt.log_height ? "(z + A₀) / d   (log₁₀(1 + h/d))" : "z / d");

  // Key: a colour bar for velocity, or the rod gradient.
  const float kx0 = right + std::max(18.f, 40 * s), kx1 = kx0 + std::max(6.f, 18 * s);
  const float ky0 = top + 2 * fs, ky1 = bottom;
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
    c.text((kx0 + kx1) / 2, ky0 - 0.8f * fs, "rod", fs, th.fg, HAlign::Center);
    c.text(kx1 + 5 * s, ky0 + fs * 0.5f, std::to_string(n) + " (top)", fs, th.fg, HAlign::Left, VAlign::Middle);
    c.text(kx1 + 5 * s, ky1 - fs * 0.5f, "1 (bottom)", fs, th.fg, HAlign::Left, VAlign::Middle);
  }
  c.finish(out);
}

}  // namespace microbed::render
