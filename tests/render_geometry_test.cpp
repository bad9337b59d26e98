// Geometry of the column frame: rods at known heights land on the expected pixel rows; the colour
// bar maps known velocities to the expected colours; the camera never clips a rod.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "microbed/render/colormap.hpp"
#include "microbed/render/scene.hpp"
#include "microbed/render/testing.hpp"
#include "render_helpers.hpp"

using namespace microbed;
using namespace microbed::render;

namespace {
FrameOptions pk_width(FrameOptions o, int w) {
  o.width = w;
  return o;
}
bool near(Image::Px p, Rgba c, int tol) {
  return std::abs(p.r - c.r * 255) <= tol && std::abs(p.g - c.g * 255) <= tol &&
         std::abs(p.b - c.b * 255) <= tol;
}
}  // namespace

TEST_CASE("render: colour map anchors (coolwarm ends and centre)") {
  const double vmax = 0.02;
  const Rgba lo = velocity_colour(-vmax, vmax), mid = velocity_colour(0, vmax),
             hi = velocity_colour(vmax, vmax);
  // Moreland's endpoints RGB(59,76,192), RGB(180,4,38) and the grey centre.
  CHECK(std::abs(lo.r * 255 - 59) < 1.5);
  CHECK(std::abs(lo.g * 255 - 76) < 1.5);
  CHECK(std::abs(lo.b * 255 - 192) < 1.5);
  CHECK(std::abs(hi.r * 255 - 180) < 1.5);
  CHECK(std::abs(hi.g * 255 - 4) < 1.5);
  CHECK(std::abs(hi.b * 255 - 38) < 1.5);
  CHECK(std::abs(mid.r * 255 - 221) < 2);
  CHECK(std::abs(mid.g - mid.b) < 0.01);
  // Beyond the range the scale saturates.
  CHECK(velocity_colour(-5, vmax).b == doctest::Approx(lo.b));
  CHECK(velocity_colour(5, vmax).r == doctest::Approx(hi.r));
}

TEST_CASE("render: rods at known heights land on the expected pixel rows") {
  // Linear camera with a fixed top of 40 d: the height axis runs from -A0 - d = -2 d to 40 d.
  const std::vector<double> zd = {1.5, 7.0, 12.0, 20.0, 33.0};
  std::vector<double> z, v;
  const double vmax = 0.02;
  for (std::size_t i = 0; i < zd.size(); ++i) {
    z.push_back(zd[i] * kD);
    v.push_back(i % 2 ? vmax : -vmax);  // saturated blue/red: easy to find
  }
  Snapshot s = render_test::snapshot(z, v);
  const FrameOptions o = testing::linear_frame_options(640, 360, vmax);
  const FrameLayout L = frame_layout(o.width, o.height);
  const ColumnView view = column_view(s, o);
  CHECK(view.y.lo == doctest::Approx(-2.0));
  CHECK(view.y.hi == doctest::Approx(40.0));
  CHECK_FALSE(view.extended);
  Image img;
  Renderer r(o.width, o.height);
  r.column(s, o, img);
  const int cx = static_cast<int>(0.5f * (L.col_x0 + L.col_x1));
  for (std::size_t i = 0; i < zd.size(); ++i) {
    // Independent of the view: a linear map of [-2 d, 40 d] onto [plot_bottom, plot_top].
    const double expected = L.plot_bottom - (zd[i] + 2.0) / 42.0 * (L.plot_bottom - L.plot_top);
    CHECK(view.row(z[i]) == doctest::Approx(expected).epsilon(1e-4));
    const double px_per_d = (L.plot_bottom - L.plot_top) / 42.0;
    // Find the run of rod-coloured pixels around the expected row.
    const Rgba col = velocity_colour(v[i], vmax);
    int first = -1, last = -1;
    for (int y = static_cast<int>(expected - 2 * px_per_d); y <= static_cast<int>(expected + 2 * px_per_d);
         ++y) {
      if (y < 0 || y >= o.height) continue;
      if (near(img.at(cx, y), col, 10)) {
        if (first < 0) first = y;
        last = y;
      }
    }
    INFO("rod " << i << " at " << zd[i] << " d, expected row " << expected);
    REQUIRE(first >= 0);
    const double centre = 0.5 * (first + last + 1);  // pixel rows are [y, y+1)
    CHECK(std::abs(centre - expected) <= 1.0);
    CHECK(last - first + 1 >= static_cast<int>(px_per_d) - 2);  // a rod is one d tall
    CHECK(last - first + 1 <= static_cast<int>(px_per_d) + 2);
  }
}

TEST_CASE("render: the colour bar maps known velocities to the expected colours") {
  Snapshot s = render_test::snapshot({0.5 * kD, 1.5 * kD}, {0.0, 0.0});
  FrameOptions o = testing::frame_options(640, 360);
  o.v_max = 0.04;
  const FrameLayout L = frame_layout(o.width, o.height);
  Image img;
  Renderer r(o.width, o.height);
  r.column(s, o, img);
  const int bx = static_cast<int>(0.5f * (L.bar_x0 + L.bar_x1));
  for (double v : {-0.036, -0.02, -0.005, 0.0, 0.01, 0.03, 0.0399}) {
    const float row = colour_bar_row(L, v, o.v_max);
    const int y = static_cast<int>(std::floor(row));
    INFO("v = " << v << " row " << row);
    CHECK(near(img.at(bx, std::min(y, static_cast<int>(L.bar_y1) - 1)), velocity_colour(v, o.v_max), 4));
  }
  // Top is +v_max (red), bottom is -v_max (blue).
  CHECK(img.at(bx, static_cast<int>(L.bar_y0) + 1).r > 150);
  CHECK(img.at(bx, static_cast<int>(L.bar_y1) - 2).b > 150);
  // A rod's centre pixel is its velocity's colour (the shading is exactly 1 on the rod's axis).
  Snapshot s2 = render_test::snapshot({5 * kD}, {0.01});
  o.scale = FrameOptions::Scale::Linear;
  o.view_top_d = 20;
  r.column(s2, o, img);
  const ColumnView view = column_view(s2, o);
  const int cx = static_cast<int>(0.5f * (L.col_x0 + L.col_x1));
  CHECK(near(img.at(cx, static_cast<int>(view.row(5 * kD))), velocity_colour(0.01, o.v_max), 4));
}

TEST_CASE("render: the camera keeps every rod in view at any height, on every scale") {
  for (auto scale : {FrameOptions::Scale::Follow, FrameOptions::Scale::Linear, FrameOptions::Scale::Log}) {
    for (double top_d : {0.5, 10.0, 300.0, 2.5e4}) {
      std::vector<double> z = {0.5 * kD, top_d * kD};
      if (top_d <= 0.5) z = {0.5 * kD};
      Snapshot s = render_test::snapshot(z, std::vector<double>(z.size(), 0.0));
      FrameOptions o;
      o.scale = scale;
      const ColumnView view = column_view(s, o);
      const FrameLayout L = frame_layout(o.width, o.height);
      for (double zi : z) {
        CHECK(view.row(zi + kD / 2) >= L.plot_top - 0.01f);
        CHECK(view.row(zi - kD / 2) <= L.plot_bottom + 0.01f);
      }
      CHECK(view.row(-s.params.a0_m()) <= L.plot_bottom);  // the plate's lowest point is in view
      // Follow: the column fills a good part of the frame (never a dot at the bottom).
      if (scale == FrameOptions::Scale::Follow && top_d > 1) {
        const float span = view.row(-s.params.a0_m()) - view.row(z.back());
        CHECK(span >= 0.5f * (L.plot_bottom - L.plot_top));
      }
    }
  }
  // A fixed top that is too low is raised, not clipped (and the frame says so).
  Snapshot s = render_test::snapshot({0.5 * kD, 80 * kD}, {0, 0});
  FrameOptions o;
  o.scale = FrameOptions::Scale::Linear;
  o.view_top_d = 20;
  const ColumnView view = column_view(s, o);
  CHECK(view.extended);
  CHECK(view.y.hi >= 80.5);
}

TEST_CASE("render: ticks and number formats") {
  const Ticks t = linear_ticks(0, 10, 5);
  REQUIRE(t.major.size() == 6);
  CHECK(t.major[1] == doctest::Approx(2));
  CHECK(t.labels[5] == "10");
  const Ticks tn = linear_ticks(-0.02, 0.02, 4);
  CHECK(tn.labels.front() == "−0.02");
  CHECK(std::find(tn.labels.begin(), tn.labels.end(), "0.00") != tn.labels.end());
  const Ticks tl = log_ticks(1e-4, 1);
  REQUIRE(tl.major.size() == 5);
  CHECK(tl.labels.front() == "10⁻⁴");
  CHECK(tl.labels.back() == "10⁰");
  CHECK(tl.minor.size() == 4 * 8);
  CHECK(nice_ceil(37) == doctest::Approx(40));
  CHECK(nice_ceil(0.011) == doctest::Approx(0.012));
  CHECK(nice_ceil(100) == doctest::Approx(100));
  CHECK(sci_text(1e-4) == "10⁻⁴");
  CHECK(sci_text(2.5e-3) == "0.0025");
  CHECK(sci_text(3.2e-5) == "3.2×10⁻⁵");
  CHECK(sci_text(12345.0) == "1.23×10⁴");
  Axis a;
  a.kind = Axis::Kind::Symlog;
  a.lo = -0.5;
  a.hi = 999;
  a.p0 = 100;
  a.p1 = 0;
  CHECK(a.map(999) == doctest::Approx(0));
  CHECK(a.map(-0.5) == doctest::Approx(100));
  CHECK(a.map(9) < a.map(0));
}

TEST_CASE("render: a comparison frame puts each law's rods on the rows of its own panel") {
  // Two laws, different rods: panel k spans [k·W/2, (k+1)·W/2); each rod is found at the row its panel's
  // camera puts it on (±1 px), in the x-range of that panel's column, and not in the other panel.
  const double vmax = 0.02;
  std::vector<Snapshot> snaps;
  const std::vector<std::vector<double>> zd = {{2.0, 10.0, 25.0}, {5.0, 18.0, 33.0}};
  for (int k = 0; k < 2; ++k) {
    std::vector<double> z, v;
    for (double d : zd[static_cast<std::size_t>(k)]) {
      z.push_back(d * kD);
      v.push_back(-vmax);  // saturated blue
    }
    snaps.push_back(render_test::snapshot(z, v));
  }
  snaps[0].params.law = Law::Crc;
  snaps[1].params.law = Law::Vdrc;
  const FrameOptions o = testing::linear_frame_options(1280, 360, vmax);
  Renderer r(640, 360);
  Image img;
  r.compare_columns(snaps, {"crc", "vdrc"}, o, img);
  REQUIRE(img.width == 1280);
  REQUIRE(img.height == 360);
  const std::vector<int> widths = split_extent(1280, 2);
  CHECK(widths == std::vector<int>{640, 640});
  const FrameLayout L = frame_layout(640, 360);
  const Rgba blue = velocity_colour(-vmax, vmax);
  for (int k = 0; k < 2; ++k) {
    FrameOptions pk = o;
    pk.width = 640;
    const ColumnView view = column_view(snaps[static_cast<std::size_t>(k)], pk);
    const int cx = 640 * k + static_cast<int>(0.5f * (L.col_x0 + L.col_x1));
    const int other = 640 * (1 - k) + static_cast<int>(0.5f * (L.col_x0 + L.col_x1));
    for (double d : zd[static_cast<std::size_t>(k)]) {
      const float expected = view.row(d * kD);
      int first = -1, last = -1;
      for (int y = static_cast<int>(expected) - 8; y <= static_cast<int>(expected) + 8; ++y)
        if (y >= 0 && y < img.height && near(img.at(cx, y), blue, 10)) {
          if (first < 0) first = y;
          last = y;
        }
      INFO("law " << k << " rod at " << d << " d, expected row " << expected);
      REQUIRE(first >= 0);
      CHECK(std::abs(0.5 * (first + last + 1) - expected) <= 1.0);
      // The other panel has no rod at this height (its rods are elsewhere).
      CHECK_FALSE(near(img.at(other, static_cast<int>(expected)), blue, 10));
    }
  }
  // The panels' titles are in the laws' colours (a pixel of the swatch at the top left of each panel).
  const float sc = L.s, ty = std::max(10.f, 26 * sc), x0 = std::max(4.f, L.axis_x - 40 * sc);
  for (int k = 0; k < 2; ++k) {
    const std::uint32_t c = law_rgb(k == 0 ? Law::Crc : Law::Vdrc);
    const Rgba want = rgb8((c >> 16) & 255, (c >> 8) & 255, c & 255);
    CHECK(near(img.at(640 * k + static_cast<int>(x0) + 3, static_cast<int>(ty)), want, 12));
  }
  // hstack / vstack keep every pixel: a picture cut in two and stacked back is the same picture.
  Image left, right;
  FrameOptions ol = pk_width(o, 640), orr = pk_width(o, 640);
  ol.label = "crc";
  ol.label_rgb = law_rgb(Law::Crc);
  orr.label = "vdrc";
  orr.label_rgb = law_rgb(Law::Vdrc);
  r.column(snaps[0], ol, left);
  r.column(snaps[1], orr, right);
  const Image both = hstack({left, right});
  CHECK(compare(both, img, 0).bad_fraction == 0.0);
  const Image tall = vstack({left, right});
  CHECK(tall.height == 720);
  CHECK(tall.at(10, 400).r == right.at(10, 40).r);
  CHECK_THROWS_AS(hstack({left, tall}), std::invalid_argument);
}

TEST_CASE("geometry: a saved comparison frame puts every law on one height scale") {
  std::vector<double> low, high, v(10, 0.0);
  for (int i = 0; i < 10; ++i) {
    low.push_back((0.5 + i) * kD);          // a resting stack, 10 d
    high.push_back((0.5 + 12.0 * i) * kD);  // a column spread over 110 d
  }
  const std::vector<Snapshot> snaps = {render_test::snapshot(low, v), render_test::snapshot(high, v)};
  for (const auto scale :
       {FrameOptions::Scale::Follow, FrameOptions::Scale::Linear, FrameOptions::Scale::Log}) {
    FrameOptions o;
    o.width = 1280;
    o.height = 360;
    o.scale = scale;
    FrameOptions each = o;
    each.width = 640;
    const double alone_low = column_view(snaps[0], each).y.hi, alone_high = column_view(snaps[1], each).y.hi;
    REQUIRE(alone_high > alone_low);  // alone, each panel would choose its own top
    const FrameOptions shared = shared_height(snaps, o);
    CHECK(shared.view_top_d == alone_high);  // the highest panel's own top
    FrameOptions pk = shared;
    pk.width = 640;
    CHECK(column_view(snaps[0], pk).y.hi == column_view(snaps[1], pk).y.hi);
    CHECK(!column_view(snaps[1], pk).extended);
    // A top given by the caller (render frames --compare's camera) is kept.
    o.view_top_d = 500;
    CHECK(shared_height(snaps, o).view_top_d == 500);
  }
}
