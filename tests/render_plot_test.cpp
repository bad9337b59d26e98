// Figure plots through the public API: files, text chunks, series colours, degenerate data.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "microbed/render/colormap.hpp"
#include "microbed/render/image.hpp"
#include "microbed/render/render.hpp"
#include "microbed/render/testing.hpp"

using namespace microbed;
using namespace microbed::render;

namespace {
int count_colour(const Image& img, Rgba c, int tol) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto p = img.at(x, y);
      if (std::abs(p.r - c.r * 255) <= tol && std::abs(p.g - c.g * 255) <= tol &&
          std::abs(p.b - c.b * 255) <= tol)
        ++n;
    }
  return n;
}
}  // namespace

TEST_CASE("render: write_plot_png draws every series in its colour and tags the file") {
  const auto dir = render_test::temp_dir("plot");
  PlotSpec p;
  p.title = "PDF of v";
  p.xlabel = "v (m/s)";
  p.ylabel = "P(v)";
  p.width = 600;
  p.height = 400;
  p.text["microbed.figure"] = "fig4";
  Series a{"crc", {}, {}, {}, Series::Style::Steps};
  Series b{"vdrc", {}, {}, {}, Series::Style::Line};
  for (int i = 0; i < 50; ++i) {
    const double x = -0.05 + 0.1 * i / 49;
    a.x.push_back(x);
    a.y.push_back(std::exp(-std::pow((x + 0.01) / 0.01, 2)));
    b.x.push_back(x);
    b.y.push_back(std::exp(-std::pow(x / 0.015, 2)));
  }
  p.series = {a, b};
  const auto path = dir / "pdf.png";
  write_plot_png(p, path.string());
  TextChunks text;
  const Image img = read_png(path, &text);
  CHECK(img.width == 600);
  CHECK(img.height == 400);
  CHECK(text["microbed.figure"] == "fig4");
  CHECK(text["Title"] == "PDF of v");
  CHECK(count_colour(img, Colormap::tab10().entry(0), 30) > 100);
  CHECK(count_colour(img, Colormap::tab10().entry(1), 30) > 100);
  CHECK(count_colour(img, Colormap::tab10().entry(2), 30) == 0);  // there is no third series
  std::filesystem::remove_all(dir);
}

TEST_CASE("render: plots survive empty, non-finite and non-positive data on log axes") {
  const auto dir = render_test::temp_dir("plot-degenerate");
  PlotSpec p;
  p.logx = p.logy = true;
  p.width = 320;
  p.height = 240;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  p.series = {Series{"empty", {}, {}, {}, Series::Style::Line},
              Series{"bad", {0, -1, nan, 1}, {1, 2, 3, nan}, {}, Series::Style::LineMarkers},
              Series{"one", {5}, {5}, {10}, Series::Style::Markers}};
  CHECK_NOTHROW(write_plot_png(p, (dir / "a.png").string()));
  PlotSpec q;
  q.width = 320;
  q.height = 240;
  CHECK_NOTHROW(write_plot_png(q, (dir / "b.png").string()));  // no series at all: "no data"
  q.x_lo = 0;
  q.x_hi = 1;
  q.y_lo = -1;
  q.y_hi = 1;
  q.series = {Series{"outside", {-5, 5}, {-5, 5}, {}, Series::Style::Line}};  // clipped to the axes
  CHECK_NOTHROW(write_plot_png(q, (dir / "c.png").string()));
  const Image img = read_png(dir / "c.png");
  // Clipping: nothing of the series colour in the left margin.
  int margin_hits = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < 20; ++x) {
      const auto px = img.at(x, y);
      if (std::abs(px.r - 31) < 20 && std::abs(px.g - 119) < 20 && std::abs(px.b - 180) < 20) ++margin_hits;
    }
  CHECK(margin_hits == 0);
  std::filesystem::remove_all(dir);
}

TEST_CASE("render: frames and space-time plots carry the parameters in PNG text chunks") {
  const auto dir = render_test::temp_dir("chunks");
  Snapshot s = render_test::snapshot({0.005, 0.02}, {0.001, -0.001});
  s.params.gamma = 7.5;
  write_column_png(s, (dir / "f.png").string());
  TextChunks t;
  read_png(dir / "f.png", &t);
  CHECK(t["microbed.params"].find("\"gamma\":7.5") != std::string::npos);
  CHECK(t["microbed.t_cycles"] == "12.25");
  CHECK(t["Software"].find("microbed") == 0);
  CHECK(t["Description"].find("gamma=7.5") != std::string::npos);
  std::filesystem::remove_all(dir);
}
