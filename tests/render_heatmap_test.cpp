// Heat maps (render/heatmap.cpp): cell geometry on log axes, colour-bar colours, marching-squares contours
// where the field crosses the level, hatching, a reference image, bad specs.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "microbed/render/colormap.hpp"
#include "microbed/render/heatmap.hpp"
#include "microbed/render/image.hpp"
#include "microbed/render/testing.hpp"
#include "render_helpers.hpp"
#include "render_references.hpp"

using namespace microbed;
using namespace microbed::render;

namespace {

bool near(Image::Px p, Rgba c, int tol) {
  return std::abs(p.r - c.r * 255) <= tol && std::abs(p.g - c.g * 255) <= tol &&
         std::abs(p.b - c.b * 255) <= tol;
}

using render_refs::grid_spec;  // the grid of the reference image, shared with the regenerating command

}  // namespace

TEST_CASE("heatmap: cell edges are the (geometric) midpoints of the grid") {
  const auto e = cell_edges({1, 10, 100}, true);
  REQUIRE(e.size() == 4);
  CHECK(e[0] == doctest::Approx(std::sqrt(0.1)));
  CHECK(e[1] == doctest::Approx(std::sqrt(10.0)));
  CHECK(e[2] == doctest::Approx(std::sqrt(1000.0)));
  CHECK(e[3] == doctest::Approx(std::sqrt(1e5)));
  const auto l = cell_edges({0, 1, 3}, false);
  CHECK(l == std::vector<double>{-0.5, 0.5, 2, 4});
  const auto one = cell_edges({5}, true);
  CHECK(one[0] == doctest::Approx(5 / std::sqrt(10.0)));
  CHECK(one[1] == doctest::Approx(5 * std::sqrt(10.0)));
}

TEST_CASE("heatmap: cells fill the log grid up to their edges (±1 px) in the scale's colours") {
  HeatmapSpec s = grid_spec(900, 600);
  s.cell_values = false;  // text would cover the cell centres
  const HeatmapLayout L = heatmap_layout(s);
  const HeatmapScale sc = heatmap_scale(s);
  Image img;
  render_heatmap(s, img);
  REQUIRE(img.width == 900);
  REQUIRE(img.height == 600);
  const auto xe = cell_edges(s.x, true), ye = cell_edges(s.y, true);
  // Pixel edges are where the log axis puts the geometric midpoints.
  for (std::size_t i = 0; i < xe.size(); ++i) CHECK(std::abs(L.x_edges[0][i] - L.x[0].map(xe[i])) <= 1.0f);
  for (std::size_t j = 0; j < ye.size(); ++j) CHECK(std::abs(L.y_edges[j] - L.y.map(ye[j])) <= 1.0f);
  // The geometric midpoint between Γ = 3 and 7 is at the same fraction of the axis as its log.
  const float f = (L.x[0].map(std::sqrt(21.0)) - L.x[0].p0) / (L.x[0].p1 - L.x[0].p0);
  CHECK(f == doctest::Approx((std::log10(std::sqrt(21.0)) - std::log10(xe[0])) /
                             (std::log10(xe[5]) - std::log10(xe[0])))
                 .epsilon(1e-4));
  // Each interior edge: 2 px on either side the pixels have the two cells' colours (exact up to ±3
  // levels: the colour map's 8-bit entries), at mid-height of every row of cells.
  const std::size_t nx = s.x.size();
  for (std::size_t j = 0; j < s.y.size(); ++j) {
    const int y = static_cast<int>(0.5f * (L.y_edges[j] + L.y_edges[j + 1]));
    for (std::size_t i = 0; i + 1 < nx; ++i) {
      const int xb = static_cast<int>(L.x_edges[0][i + 1]);
      INFO("edge " << i + 1 << " of row " << j << " at x = " << xb);
      CHECK(near(img.at(xb - 2, y), sc.colour(s.panels[0].z[j * nx + i]), 3));
      CHECK(near(img.at(xb + 2, y), sc.colour(s.panels[0].z[j * nx + i + 1]), 3));
    }
  }
  // Rows likewise, along the middle of the second column.
  const int x = static_cast<int>(0.5f * (L.x_edges[0][1] + L.x_edges[0][2]));
  for (std::size_t j = 0; j + 1 < s.y.size(); ++j) {
    const int yb = static_cast<int>(L.y_edges[j + 1]);  // between row j (below) and j + 1 (above)
    CHECK(near(img.at(x, yb + 2), sc.colour(s.panels[0].z[j * nx + 1]), 3));
    CHECK(near(img.at(x, yb - 2), sc.colour(s.panels[0].z[(j + 1) * nx + 1]), 3));
  }
}

TEST_CASE(
    "heatmap: the colour bar runs the colour map from the smallest value (bottom) to the largest (top)") {
  HeatmapSpec s = grid_spec(900, 600);
  const HeatmapLayout L = heatmap_layout(s);
  const HeatmapScale sc = heatmap_scale(s);
  double lo = 1e9, hi = -1e9;
  for (double v : s.panels[0].z) lo = std::min(lo, v), hi = std::max(hi, v);
  CHECK(sc.lo == lo);
  CHECK(sc.hi == hi);
  Image img;
  render_heatmap(s, img);
  const int bx = static_cast<int>(0.5f * (L.bar_x0 + L.bar_x1));
  for (double f : {0.02, 0.25, 0.5, 0.75, 0.98}) {
    const int y = static_cast<int>(std::floor(L.bar_y1 - f * (L.bar_y1 - L.bar_y0)));
    INFO("fraction " << f << " row " << y);
    // One row of the bar spans 1/(bar height) of the map: within 2 levels of the colour at f.
    CHECK(near(img.at(bx, y), Colormap::viridis().at(f), 3));
    CHECK(sc.fraction(lo + f * (hi - lo)) == doctest::Approx(f));
  }
  // Diverging: centred on 1 on a log scale, symmetric (r and 1/r at equal distances from the centre).
  HeatmapSpec d = s;
  d.scale = HeatmapSpec::Scale::Diverging;
  d.panels[0].z.assign(d.panels[0].z.size(), 1.2);
  d.panels[0].z[0] = 0.8;
  d.panels[0].z[1] = 2.5;
  const HeatmapScale ds = heatmap_scale(d);
  CHECK(ds.fraction(1.0) == doctest::Approx(0.5));
  CHECK(ds.hi == doctest::Approx(2.5));
  CHECK(ds.lo == doctest::Approx(1 / 2.5));
  CHECK(ds.fraction(2.0) + ds.fraction(0.5) == doctest::Approx(1.0));
  CHECK(near(Image::Px{0, 0, 0}, rgb8(0, 0, 0), 0));
  const Rgba mid = Colormap::coolwarm().at(0.5);
  CHECK(std::abs(ds.colour(1.0).r - mid.r) < 1e-6f);
}

TEST_CASE("heatmap: marching squares puts the contour where the field crosses the level") {
  // z = log10(x) on a log grid in x (constant in y): the contour z = L is the vertical line x = 10^L,
  // exactly (interpolation is linear in the axis coordinate log10 x, and so is z).
  const std::vector<double> x{1, 2, 5, 10, 20}, y{1e-4, 1e-2, 1};
  std::vector<double> z;
  for (std::size_t j = 0; j < y.size(); ++j)
    for (double v : x) z.push_back(std::log10(v));
  for (double level : {0.15, 0.5, 1.2}) {
    const auto segs = contour_segments(x, y, z, level, true, true);
    CHECK(segs.size() == y.size() - 1);  // one segment per row of squares
    for (const auto& s : segs) {
      CHECK(s.x0 == doctest::Approx(std::pow(10.0, level)));
      CHECK(s.x1 == doctest::Approx(std::pow(10.0, level)));
    }
  }
  CHECK(contour_segments(x, y, z, 2.0, true, true).empty());   // above the field
  CHECK(contour_segments(x, y, z, -0.1, true, true).empty());  // below it
  // A field of two variables: z = u + w in axis coordinates; every endpoint lies on u + w = L.
  std::vector<double> z2;
  for (double w : y)
    for (double u : x) z2.push_back(std::log10(u) + 0.5 * std::log10(w));
  const auto segs2 = contour_segments(x, y, z2, -0.3, true, true);
  REQUIRE(!segs2.empty());
  for (const auto& s : segs2) {
    CHECK(std::log10(s.x0) + 0.5 * std::log10(s.y0) == doctest::Approx(-0.3));
    CHECK(std::log10(s.x1) + 0.5 * std::log10(s.y1) == doctest::Approx(-0.3));
  }
  // A NaN corner removes its squares only.
  z[1] = NAN;
  CHECK(contour_segments(x, y, z, 0.15, true, true).size() == 1);
  // Saddle: two segments, no crossing through the middle when the centre is low.
  const std::vector<double> sx{1, 2}, sy{1, 2},
      sz{1, 0, 1, 0};  // (0,0)=1 (1,0)=0 (0,1)=1 (1,1)=0 -> not a saddle
  CHECK(contour_segments(sx, sy, sz, 0.5, false, false).size() == 1);
  const std::vector<double> saddle{1, 0, 0,
                                   1};  // high corners at bottom-left and top-right, centre 0.5 (high)
  CHECK(contour_segments(sx, sy, saddle, 0.6, false, false).size() == 2);
}

TEST_CASE("heatmap: drawn contour lines are on the crossing, and hatched cells carry lines") {
  HeatmapSpec s = grid_spec(900, 600);
  s.cell_values = false;
  const double level = 2.1;  // z = log10 Γ + 0.25 log10(g/1e-4) + 1 crosses 2.1 at log10 Γ = 1.1 - 0.25 k
  s.contours = {level};
  s.contour_labels = false;  // a label box would change pixels away from the line
  Image plain, with;
  HeatmapSpec s0 = s;
  s0.contours.clear();
  render_heatmap(s0, plain);
  render_heatmap(s, with);
  const HeatmapLayout L = heatmap_layout(s);
  // Along the middle row between the centres of g rows 1 and 2, log10(g/1e-4) = 1.5 at the half-way row in
  // axis coordinates: the crossing is at log10 Γ = 1.1 - 0.375.
  const float y = 0.5f * (L.y.map(1e-3) + L.y.map(1e-2));
  const float xc = L.x[0].map(std::pow(10.0, 1.1 - 0.375));
  int dark_near = 0, changed_far = 0;
  for (int dx = -2; dx <= 2; ++dx) {
    const auto p = with.at(static_cast<int>(std::round(xc)) + dx, static_cast<int>(y));
    if (p.r < 60 && p.g < 60 && p.b < 60) ++dark_near;
  }
  CHECK(dark_near >= 1);
  // Away from the line (> 10 px, inside the plot) nothing changed on that row.
  for (int x = static_cast<int>(L.x[0].p0) + 3; x < static_cast<int>(L.x[0].p1) - 3; ++x) {
    if (std::abs(x - xc) < 10) continue;
    const auto a = with.at(x, static_cast<int>(y)), b = plain.at(x, static_cast<int>(y));
    if (a.r != b.r || a.g != b.g || a.b != b.b) ++changed_far;
  }
  CHECK(changed_far == 0);
  // Hatching: a flagged cell has dark hatch pixels, an unflagged one is flat.
  HeatmapSpec h = s0;
  h.panels[0].flagged.assign(h.panels[0].z.size(), 0);
  h.panels[0].flagged[0] = 1;
  Image hi;
  render_heatmap(h, hi);
  auto varied = [&](const Image& im, std::size_t i, std::size_t j) {
    int n = 0;
    const Image::Px ref =
        im.at(static_cast<int>(L.x_edges[0][i] + 3), static_cast<int>(L.y_edges[j + 1] + 3));
    for (int yy = static_cast<int>(L.y_edges[j + 1]) + 3; yy < static_cast<int>(L.y_edges[j]) - 3; ++yy)
      for (int xx = static_cast<int>(L.x_edges[0][i]) + 3; xx < static_cast<int>(L.x_edges[0][i + 1]) - 3;
           ++xx) {
        const auto p = im.at(xx, yy);
        if (std::abs(p.r - ref.r) + std::abs(p.g - ref.g) + std::abs(p.b - ref.b) > 30) ++n;
      }
    return n;
  };
  CHECK(varied(hi, 0, 0) > 20);
  CHECK(varied(hi, 1, 0) == 0);
  CHECK(varied(plain, 0, 0) == 0);
}

TEST_CASE("heatmap: categorical panels side by side with a legend") {
  HeatmapSpec s = grid_spec(0, 500);
  s.scale = HeatmapSpec::Scale::Categorical;
  s.categories = {"fluidised", "condensed", "locked", "guard-set"};
  s.panels[0].title = "crc";
  for (std::size_t k = 0; k < s.panels[0].z.size(); ++k) s.panels[0].z[k] = static_cast<double>(k % 4);
  s.panels.push_back(s.panels[0]);
  s.panels[1].title = "vdrc";
  s.panels[1].z[3] = NAN;
  const HeatmapLayout L = heatmap_layout(s);
  CHECK(L.width == 300 + 780 * 2);
  REQUIRE(L.x.size() == 2);
  CHECK(L.x[1].p0 > L.x[0].p1);
  Image img;
  render_heatmap(s, img);
  const HeatmapScale sc = heatmap_scale(s);
  const int y = static_cast<int>(0.5f * (L.y_edges[0] + L.y_edges[1]));
  for (std::size_t i = 0; i < 3; ++i) {
    const int x0 = static_cast<int>(0.5f * (L.x_edges[0][i] + L.x_edges[0][i + 1]));
    const int x1 = static_cast<int>(0.5f * (L.x_edges[1][i] + L.x_edges[1][i + 1]));
    CHECK(near(img.at(x0, y), Colormap::tab10().entry(static_cast<int>(i)), 2));
    CHECK(near(img.at(x1, y), sc.colour(static_cast<double>(i)), 2));
  }
  const int x3 = static_cast<int>(0.5f * (L.x_edges[1][3] + L.x_edges[1][4]));
  CHECK(near(img.at(x3, y), HeatmapScale::no_data(), 2));
}

TEST_CASE("heatmap: bad specs are refused with a message, and nothing is written") {
  const auto dir = render_test::temp_dir("heatmap-bad");
  HeatmapSpec s = grid_spec(600, 400);
  s.x = {1, 3, 2, 4, 5};
  CHECK_THROWS_WITH_AS(write_heatmap_png(s, (dir / "a.png").string()),
                       doctest::Contains("strictly increasing"), BadArgument);
  s = grid_spec(600, 400);
  s.x[0] = 0;
  CHECK_THROWS_AS(write_heatmap_png(s, (dir / "b.png").string()), BadArgument);
  s = grid_spec(600, 400);
  s.panels[0].z.pop_back();
  CHECK_THROWS_AS(write_heatmap_png(s, (dir / "c.png").string()), BadArgument);
  s = grid_spec(20, 400);
  CHECK_THROWS_AS(write_heatmap_png(s, (dir / "d.png").string()), BadArgument);
  CHECK(std::filesystem::is_empty(dir));
  std::filesystem::remove_all(dir);
}

TEST_CASE("heatmap: reference image (480x320, values, contours, hatching, diverging scale)") {
  testing::check_against_reference(render_refs::heatmap(), "heatmap_480x320.png");
}
