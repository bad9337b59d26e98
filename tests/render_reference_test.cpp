// Small reference images (tests/data/render/*.png) compared with a tolerance, not bit for bit: FreeType
// hinting and llvmpipe rasterisation may move a few edge pixels between versions.
//
// Regenerate them deliberately (after a change that is meant to alter the pictures), then LOOK at them:
//   MICROBED_REGEN_REFS=1 ./build/<dir>/tests/microbed_render_tests -tc='render: reference*'
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "microbed/render/image.hpp"
#include "microbed/render/scene.hpp"
#include "microbed/render/testing.hpp"

using namespace microbed;
using namespace microbed::render;

namespace {

const std::filesystem::path kRefDir = std::filesystem::path(MICROBED_TEST_DIR) / "data" / "render";

void check_against_reference(const Image& img, const std::string& name) {
  const auto ref = kRefDir / name;
  const char* regen = std::getenv("MICROBED_REGEN_REFS");
  if (regen && std::string(regen) == "1") {
    std::filesystem::create_directories(kRefDir);
    write_png(img, ref, {{"Title", "microbed render reference " + name}}, PngOptions{9, false});
    MESSAGE("regenerated " << ref.string());
    return;
  }
  INFO("reference " << ref.string() << " (regenerate with MICROBED_REGEN_REFS=1, see docs/RENDER.md)");
  REQUIRE(std::filesystem::exists(ref));
  const Image want = read_png(ref);
  REQUIRE(want.width == img.width);
  REQUIRE(want.height == img.height);
  const ImageDiff d = compare(img, want, 48);
  INFO("pixels off by more than 48: " << 100 * d.bad_fraction << "%, mean |diff| " << d.mean_abs);
  CHECK(d.bad_fraction < 0.01);
  CHECK(d.mean_abs < 2.0);
  if (d.bad_fraction >= 0.01 || d.mean_abs >= 2.0) {
    const auto got = std::filesystem::temp_directory_path() / ("microbed-got-" + name);
    write_png(img, got);
    MESSAGE("the picture drawn now is in " << got.string());
  }
}

Snapshot reference_snapshot() {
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

}  // namespace

TEST_CASE("render: reference column frame (follow camera)") {
  Renderer r(480, 270);
  FrameOptions o;
  o.width = 480;
  o.height = 270;
  Image img;
  r.column(reference_snapshot(), o, img);
  check_against_reference(img, "frame_follow_480x270.png");
}

TEST_CASE("render: reference column frame (log camera)") {
  Renderer r(480, 270);
  FrameOptions o;
  o.width = 480;
  o.height = 270;
  o.scale = FrameOptions::Scale::Log;
  Snapshot s = reference_snapshot();
  s.z.back() = 400 * kD;  // one rod far up: the log scale shows both
  Image img;
  r.column(s, o, img);
  check_against_reference(img, "frame_log_480x270.png");
}

TEST_CASE("render: reference space-time plot") {
  SpaceTime st;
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
  Renderer r(480, 270);
  Image img;
  SpaceTimeOptions o;
  o.width = 480;
  o.height = 270;
  r.spacetime(st, o, img);
  check_against_reference(img, "spacetime_480x270.png");
  o.colour_by_velocity = true;
  r.spacetime(st, o, img);
  check_against_reference(img, "spacetime_velocity_480x270.png");
}

TEST_CASE("render: reference line plot (log axes, error bars, legend, steps)") {
  PlotSpec p;
  p.title = "λ against Γ";
  p.xlabel = "Γ";
  p.ylabel = "λ";
  p.logx = true;
  p.logy = true;
  p.width = 480;
  p.height = 320;
  Series a{"VDRC 10⁻⁴ g",
           {2, 3, 5, 10, 20},
           {0.5, 0.9, 1.8, 4.0, 9.0},
           {0.05, 0.1, 0.2, 0.3, 1.0},
           Series::Style::LineMarkers};
  Series b{"CRC", {2, 3, 5, 10, 20}, {0.3, 0.5, 0.9, 2.0, 4.2}, {}, Series::Style::Markers};
  Series c{"steps", {2, 4, 8, 16}, {0.2, 0.25, 0.4, 0.8}, {}, Series::Style::Steps};
  p.series = {a, b, c};
  Renderer r(480, 320);
  Image img;
  r.plot(p, img);
  check_against_reference(img, "plot_log_480x320.png");
}

TEST_CASE("render: reference comparison frame (two laws side by side)") {
  Renderer r(480, 270);
  FrameOptions o;
  o.width = 960;
  o.height = 270;
  Snapshot a = reference_snapshot(), b = reference_snapshot();
  a.params.law = Law::Crc;
  b.params.law = Law::Vdrc;
  for (double& z : b.z) z *= 1.6;  // VDRC's column is taller
  b.lambda = 5.1;
  Image img;
  r.compare_columns({a, b}, {"crc", "vdrc"}, o, img);
  check_against_reference(img, "compare_960x270.png");
}
