#pragma once
// The scenes behind render.hpp: the column frame, the space-time plot and line/histogram plots, drawn
// on a Canvas by a Renderer that owns its OSMesa context. Also the pure geometry (axes, ticks, the
// column camera, the colour bar) that tests check pixel rows against.
#include <string>
#include <vector>

#include "microbed/render/canvas.hpp"
#include "microbed/render/context.hpp"
#include "microbed/render/image.hpp"
#include "microbed/render/render.hpp"

namespace microbed::render {

// ------------------------------------------------------------------ axes and ticks
struct Ticks {
  std::vector<double> major, minor;  // data values
  std::vector<std::string> labels;   // one per major tick
};

// An axis mapping data values to pixels. Linear: identity; Log: log10(v) (v > 0);
// Symlog: log10(1 + v) for heights v >= -0.5 (used for the column's log scale, v in d).
struct Axis {
  enum class Kind { Linear, Log, Symlog } kind = Kind::Linear;
  double lo = 0, hi = 1;  // data values at p0 and p1
  float p0 = 0, p1 = 1;   // pixel coordinates
  double coord(double v) const;
  float map(double v) const;
  Ticks ticks(int target = 6) const;
};

Ticks linear_ticks(double lo, double hi, int target = 6);
Ticks log_ticks(double lo, double hi);     // lo, hi > 0
Ticks symlog_ticks(double lo, double hi);  // 0, 1, 10, 100, ... with minor 2..9
// Smallest of {1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8} x 10^k that is >= x (x > 0).
double nice_ceil(double x);
// "10⁻⁴", "2.5×10⁻³", or plain "0.25" / "120" when 1e-3 <= |x| < 1e4.
std::string sci_text(double x, int significant = 3);
std::string superscript(long n);
// A plain number with a real minus sign, `significant` digits at most.
std::string num_text(double x, int significant = 3);

// ------------------------------------------------------------------ column frame geometry
struct FrameLayout {
  float s;  // scale of margins and fonts (1 at 1280x720)
  int font_px;
  float plot_top, plot_bottom;           // rows of the height axis' range
  float axis_x;                          // x of the height axis
  float col_x0, col_x1;                  // the column
  float bar_x0, bar_x1, bar_y0, bar_y1;  // the colour bar (integers)
  float panel_x0, panel_x1;              // the text / inset panel
};
FrameLayout frame_layout(int width, int height);

struct ColumnView {
  FrameOptions::Scale scale = FrameOptions::Scale::Follow;
  Axis y;  // data value = z/d (follow, linear) or (z + A0)/d (log)
  double a0_m = 0;
  bool extended = false;           // the scale's natural top was raised to keep a rod in view
  double value(double z_m) const;  // z (m) -> axis data value
  float row(double z_m) const { return y.map(value(z_m)); }
  std::string axis_title() const;
};
// The camera of a frame (see docs/RENDER.md): never clips a rod, never leaves the frame empty.
ColumnView column_view(const Snapshot& s, const FrameOptions& opt);
// A comparison frame's options with one height scale for every panel: unless opt.view_top_d is set, the
// top the highest panel would choose alone (write_compare_png uses it, as render frames --compare does).
FrameOptions shared_height(const std::vector<Snapshot>& snaps, const FrameOptions& opt);
// The velocity scale: ±v_max (m/s); automatic = nice_ceil(2 A0 ω).
double colour_vmax(const Params& p, const FrameOptions& opt);
// Row of velocity v on the colour bar (top = +v_max).
float colour_bar_row(const FrameLayout& L, double v, double vmax);

// ------------------------------------------------------------------ the renderer
class Renderer {
 public:
  // Creates the OSMesa context (throws NoContextError) and the canvas.
  explicit Renderer(int width = 640, int height = 480);
  void column(const Snapshot& s, const FrameOptions& opt, Image& out);
  void spacetime(const SpaceTime& st, const SpaceTimeOptions& opt, Image& out);
  void plot(const PlotSpec& spec, Image& out);
  // A comparison (render.hpp): panels drawn one by one and put side by side / stacked.
  void compare_columns(const std::vector<Snapshot>& snaps, const std::vector<std::string>& labels,
                       const FrameOptions& opt, Image& out);
  void compare_spacetime(const std::vector<SpaceTime>& st, const std::vector<std::string>& labels,
                         const SpaceTimeOptions& opt, Image& out);
  Context& context() { return ctx_; }
  Canvas& canvas() { return canvas_; }

 private:
  Context ctx_;
  Canvas canvas_;
};

// The calling thread's renderer (created on first use, reused by write_*_png).
Renderer& thread_renderer();

// PNG chunks of a snapshot (params + time), of a space-time window, of a plot.
TextChunks frame_chunks(const Snapshot& s, const FrameOptions& opt);
// Of a comparison: microbed.compare = the laws (compare_names), microbed.params.<law> = each law's
// parameters.
TextChunks compare_chunks(const std::vector<Params>& params, const std::vector<std::string>& labels);
// Images side by side (same height) / stacked (same width) into one top-down image.
Image hstack(const std::vector<Image>& parts);
Image vstack(const std::vector<Image>& parts);
// The widths (heights) of K panels sharing `total` pixels: total/K each, the remainder to the last.
std::vector<int> split_extent(int total, int k);

}  // namespace microbed::render
