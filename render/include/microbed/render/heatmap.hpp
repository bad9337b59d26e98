#pragma once
// Heat maps: a field on a rectangular grid of cells (cell centres on linear or log axes), one or more
// panels side by side with one colour scale (sequential viridis, optionally on a log scale; diverging
// coolwarm centred on a value on a log scale; or categorical tab10 with a legend), a colour bar with
// ticks and a title with units, contour lines (marching squares) and hatched cells. See docs/RENDER.md.
//
// The geometry (cell edges, the layout, the colour scale, the contour segments) is pure and public so
// tests can check pixels against it.
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "microbed/render/canvas.hpp"
#include "microbed/render/image.hpp"
#include "microbed/render/scene.hpp"

namespace microbed::render {

struct HeatmapSpec {
  std::string title, xlabel, ylabel, zlabel;  // zlabel: colour bar title (with units)
  std::vector<double> x, y;                   // cell centres, strictly increasing (> 0 on a log axis)
  bool logx = true, logy = true;
  struct Panel {
    std::string title;
    std::vector<double> z;               // z[j * x.size() + i]; NaN = no data (grey)
    std::vector<unsigned char> flagged;  // empty or same size; 1 = hatched
  };
  std::vector<Panel> panels;
  std::string flag_label = "hatched: flagged";
  enum class Scale { Sequential, Diverging, Categorical } scale = Scale::Sequential;
  bool log_z = false;                       // sequential on log10(z) (non-positive z: no colour)
  double centre = 1;                        // diverging: colour-map centre; the scale is log(z / centre)
  std::vector<double> contours;             // levels; lines where the field crosses them
  bool contour_labels = true;               // each level written at its longest segment
  std::vector<std::string> categories;      // categorical: z = index into this
  bool cell_values = true;                  // print each value in its cell when it fits
  int width = 0, height = 760;              // width 0: 300 + 780 per panel
  std::map<std::string, std::string> text;  // PNG text chunks
  // Colour range (NaN: from the data).
  double z_lo = std::numeric_limits<double>::quiet_NaN(), z_hi = std::numeric_limits<double>::quiet_NaN();
};

// Edges (data values) of the cells around the given centres: midpoints between neighbours (geometric
// midpoints on a log axis), the outer edges as far out as the neighbouring midpoint (half a decade for a
// single value on a log axis, ±0.5 on a linear one). Size centres.size() + 1.
std::vector<double> cell_edges(const std::vector<double>& centres, bool log);

struct HeatmapLayout {
  int width = 0, height = 0;
  float s = 1;                              // scale of fonts and margins
  int fs = 14;                              // font size
  std::vector<Axis> x;                      // per panel (pixel columns)
  Axis y;                                   // shared (p0 = bottom row, p1 = top row)
  std::vector<std::vector<float>> x_edges;  // per panel: pixel columns of the cell edges (rounded)
  std::vector<float> y_edges;  // pixel rows of the cell edges, y_edges[0] at the bottom (rounded)
  float bar_x0 = 0, bar_x1 = 0, bar_y0 = 0,
        bar_y1 = 0;  // colour bar (or legend box top-left at bar_x0, bar_y0)
};
HeatmapLayout heatmap_layout(const HeatmapSpec& spec);

// The colour scale: value -> colour, and value -> position on the colour bar (0 bottom, 1 top).
struct HeatmapScale {
  HeatmapSpec::Scale kind = HeatmapSpec::Scale::Sequential;
  bool log = false;
  double lo = 0, hi = 1;  // ends of the bar (data values)
  double centre = 1;
  int categories = 0;
  double fraction(double v) const;  // NaN for no colour
  Rgba colour(double v) const;      // no-data grey for NaN / out-of-domain
  static Rgba no_data() { return rgb8(200, 200, 200); }
};
HeatmapScale heatmap_scale(const HeatmapSpec& spec);

// Marching squares over the grid of cell centres: the segments where the bilinear field crosses
// `level`, interpolated linearly along the square edges in axis coordinates (log10 on a log axis) and
// returned in data values. Squares with a NaN corner are skipped; saddles are resolved by the mean of
// the four corners.
struct ContourSegment {
  double x0, y0, x1, y1;
};
std::vector<ContourSegment> contour_segments(const std::vector<double>& x, const std::vector<double>& y,
                                             const std::vector<double>& z, double level, bool logx,
                                             bool logy);

// Draw the heat map into `out` (with the calling thread's renderer) / and write it as PNG (atomic).
void render_heatmap(const HeatmapSpec& spec, Image& out);
void write_heatmap_png(const HeatmapSpec& spec, const std::string& path);

}  // namespace microbed::render
