#pragma once
// The reference images of the renderer's tests (tests/data/render/*.png): what each one draws, in one
// place, so that the tests (tests/render_reference_test.cpp, tests/render_heatmap_test.cpp) compare exactly
// what the regenerating command (tests/regen_render_refs.cpp, scripts/regen-render-refs) writes.
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "microbed/render/heatmap.hpp"
#include "microbed/render/image.hpp"
#include "microbed/render/scene.hpp"
#include "microbed/render/testing.hpp"

namespace microbed::render_refs {

using render::Image;

inline std::filesystem::path source_dir() {
  return std::filesystem::path(MICROBED_TEST_DIR) / "data" / "render";
}

// A (Γ, g)-like grid: 5 Γ on a log grid, 4 g on a log grid, z = log10(Γ) + 0.25 log10(g/1e-4) + 1.
inline render::HeatmapSpec grid_spec(int width, int height) {
  render::HeatmapSpec s;
  s.title = "test field";
  s.xlabel = "Γ";
  s.ylabel = "g / g₀";
  s.zlabel = "z (units)";
  s.x = {1.5, 3, 7, 15, 50};
  s.y = {1e-4, 1e-3, 1e-2, 1};
  s.width = width;
  s.height = height;
  render::HeatmapSpec::Panel p;
  for (double g : s.y)
    for (double gm : s.x) p.z.push_back(std::log10(gm) + 0.25 * std::log10(g / 1e-4) + 1);
  s.panels.push_back(p);
  return s;
}

inline Snapshot reference_snapshot() {
  std::vector<double> z, v;
  for (int i = 0; i < 8; ++i) {
    z.push_back((0.5 + 1.6 * i + 0.15 * i * i) * kD);
    v.push_back(0.015 * std::sin(1.7 * i));
  }
  Snapshot s = render_test::snapshot(z, v);
  s.t_cycles = 42.5;
  s.time_s = 42.5 * s.params.period();
  s.plate_z = 0.6 * s.params.a0_m();
  s.plate_v = 0.004;
  s.lambda = 3.25;
  s.lambda_err = 0.12;
  s.zbar = 1.5;
  s.zbar_err = 0.05;
  s.samples = 425;
  s.err_factor = 1.0;  // the run's correlation check trusts the error bars: the frame shows them
  s.collisions = 5000;
  s.v_hist = Histogram(-0.04, 0.04, 40);
  for (int b = 0; b < 40; ++b)
    s.v_hist.counts[static_cast<std::size_t>(b)] = 100 * std::exp(-std::pow((b - 19.5) / 7.0, 2));
  s.v_hist.total = 1000;
  return s;
}

inline Image frame_follow() {
  render::Renderer r(480, 270);
  render::FrameOptions o;
  o.width = 480;
  o.height = 270;
  Image img;
  r.column(reference_snapshot(), o, img);
  return img;
}

inline Image frame_log() {
  render::Renderer r(480, 270);
  render::FrameOptions o;
  o.width = 480;
  o.height = 270;
  o.scale = render::FrameOptions::Scale::Log;
  Snapshot s = reference_snapshot();
  s.z.back() = 400 * kD;  // one rod far up: the log scale shows both
  Image img;
  r.column(s, o, img);
  return img;
}

inline Image spacetime(bool by_velocity) {
  render::SpaceTime st;
  st.params = scenario::paper_default();
  st.params.n = 3;
  const double g = st.params.g(), A = st.params.a0_m(), w = 2 * kPi;
  for (int k = 0; k <= 400; ++k) {
    const double t = k / 100.0;  // 4 cycles
    st.t_cycles.push_back(t);
    st.plate_z.push_back(A * std::sin(w * t));
    std::vector<double> z(3), v(3);
    for (int i = 0; i < 3; ++i) {
      const double ph = std::fmod(t + 0.3 * i, 2.0);  // a bouncing parabola of period 2 cycles
      const double T = ph * st.params.period();
      const double v0 = 0.5 * g * 2.0 * st.params.period();
      z[static_cast<std::size_t>(i)] = (0.5 + i) * kD + A + v0 * T - 0.5 * g * T * T;
      v[static_cast<std::size_t>(i)] = v0 - g * T;
    }
    st.z.push_back(z);
    st.v.push_back(v);
  }
  render::Renderer r(480, 270);
  Image img;
  render::SpaceTimeOptions o;
  o.width = 480;
  o.height = 270;
  o.colour_by_velocity = by_velocity;
  r.spacetime(st, o, img);
  return img;
}

inline Image plot_log() {
  render::PlotSpec p;
  p.title = "λ against Γ";
  p.xlabel = "Γ";
  p.ylabel = "λ";
  p.logx = true;
  p.logy = true;
  p.width = 480;
  p.height = 320;
  using render::Series;
  Series a{"VDRC 10⁻⁴ g",
           {2, 3, 5, 10, 20},
           {0.5, 0.9, 1.8, 4.0, 9.0},
           {0.05, 0.1, 0.2, 0.3, 1.0},
           Series::Style::LineMarkers};
  Series b{"CRC", {2, 3, 5, 10, 20}, {0.3, 0.5, 0.9, 2.0, 4.2}, {}, Series::Style::Markers};
  Series c{"steps", {2, 4, 8, 16}, {0.2, 0.25, 0.4, 0.8}, {}, Series::Style::Steps};
  p.series = {a, b, c};
  render::Renderer r(480, 320);
  Image img;
  r.plot(p, img);
  return img;
}

inline Image compare_frame() {
  render::Renderer r(480, 270);
  render::FrameOptions o;
  o.width = 960;
  o.height = 270;
  Snapshot a = reference_snapshot(), b = reference_snapshot();
  a.params.law = Law::Crc;
  b.params.law = Law::Vdrc;
  for (double& z : b.z) z *= 1.6;  // VDRC's column is taller
  b.lambda = 5.1;
  Image img;
  r.compare_columns({a, b}, {"crc", "vdrc"}, o, img);
  return img;
}

inline Image heatmap() {
  render::HeatmapSpec s = grid_spec(480, 320);
  s.scale = render::HeatmapSpec::Scale::Diverging;
  for (double& v : s.panels[0].z) v = std::pow(10.0, (v - 2) * 0.6);  // ratios about 0.4 ... 2.5
  s.contours = {1.1, 1.5, 2};
  s.panels[0].flagged.assign(s.panels[0].z.size(), 0);
  s.panels[0].flagged[2] = s.panels[0].flagged[13] = 1;
  s.panels[0].z[7] = NAN;
  s.flag_label = "hatched: error > 5 %";
  Image img;
  render::render_heatmap(s, img);
  return img;
}

struct Reference {
  std::string name;  // the file in tests/data/render
  std::function<Image()> draw;
};

inline std::vector<Reference> all() {
  return {{"frame_follow_480x270.png", frame_follow},
          {"frame_log_480x270.png", frame_log},
          {"spacetime_480x270.png", [] { return spacetime(false); }},
          {"spacetime_velocity_480x270.png", [] { return spacetime(true); }},
          {"plot_log_480x320.png", plot_log},
          {"compare_960x270.png", compare_frame},
          {"heatmap_480x320.png", heatmap}};
}

// The one writer of a reference image (the regenerating command).
inline void write_reference(const Image& img, const std::filesystem::path& path) {
  render::write_png(img, path, {{"Title", "microbed render reference " + path.filename().string()}},
                    render::PngOptions{9, false});
}

}  // namespace microbed::render_refs
