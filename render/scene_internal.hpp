#pragma once
// Private helpers shared by the scenes (frame.cpp, spacetime.cpp, plot.cpp).
#include <string>

#include "microbed/render/scene.hpp"

namespace microbed::render::detail {

struct Theme {
  Rgba bg, bg2, fg, axis, grid, muted, box;
};
Theme dark_theme();
Theme light_theme();

// Axis frame around [x.p0,x.p1] x [y.p1,y.p0] (y.p0 is the bottom row), ticks, tick labels, optional
// grid, and axis titles.
void draw_axes(Canvas& c, const Axis& x, const Axis& y, const Theme& th, int fs, float s, bool grid,
               const std::string& xlabel, const std::string& ylabel);

// A complete line/histogram plot (title, axes, series, legend) inside the rectangle.
void draw_plot(Canvas& c, const PlotSpec& spec, float x0, float y0, float x1, float y1, const Theme& th,
               int fs, float s);

// Liang–Barsky: clip the segment to the rectangle; false when nothing is left.
bool clip_segment(float& x0, float& y0, float& x1, float& y1, float rx0, float ry0, float rx1, float ry1);

std::string law_text(const Params& p);  // the law's name and its parameters (ε = 0.92, v_c = 0.313 m/s)

}  // namespace microbed::render::detail
