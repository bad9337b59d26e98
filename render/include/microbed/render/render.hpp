#pragma once
// The renderer's public API: pure drawing functions of a Snapshot (or of plot data) into PNG files.
// Every function throws std::runtime_error with a one-line message naming the problem (bad size,
// unwritable path, no OSMesa) — commands map that to exit status 2.
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "microbed/snapshot.hpp"

namespace microbed::render {

struct FrameOptions {
  int width = 1280, height = 720;
  enum class Scale { Follow, Linear, Log } scale = Scale::Follow;  // height axis of the column
  std::map<std::string, std::string> text;  // extra PNG tEXt chunks (parameters are always added)
  // Added by the renderer (all optional; see docs/RENDER.md "Camera"):
  double view_top_d = 0;  // > 0: top of the view in d (z/d for follow/linear, (z+A0)/d for log)
  double v_max = 0;       // colour scale ±v_max in m/s; 0 = automatic (2·A0·ω, rounded up)
  int samples = 0;        // MSAA samples (0 = off: a frame is axis-aligned; 4 for smoother edges)
  int png_compression = 1;  // zlib level 0..9
};
// One column frame: rods coloured by velocity with a colour bar, the plate, a height scale in d, and a
// text overlay (t in cycles, Γ, g, law, N, running λ). Written atomically.
void write_column_png(const Snapshot& s, const std::string& path, const FrameOptions& opt = {});

// Space-time data: rod heights (m) and the plate (m) at a sequence of times (cycles).
struct SpaceTime {
  Params params;
  std::vector<double> t_cycles;            // size T
  std::vector<double> plate_z;             // size T
  std::vector<std::vector<double>> z;      // T rows of N heights
  std::vector<std::vector<double>> v;      // T rows of N velocities (may be empty)
};
struct SpaceTimeOptions {
  int width = 1280, height = 720;
  bool colour_by_velocity = false;  // else one colour per rod
  bool log_height = false;
  std::map<std::string, std::string> text;  // extra PNG tEXt chunks (added by the renderer)
};
void write_spacetime_png(const SpaceTime& st, const std::string& path, const SpaceTimeOptions& opt = {});

// Line and histogram plots for the study's figures.
struct Series {
  std::string name;
  std::vector<double> x, y, yerr;  // yerr empty = no error bars
  enum class Style { Line, Markers, LineMarkers, Steps } style = Style::LineMarkers;
};
struct PlotSpec {
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;
  std::vector<Series> series;
  int width = 1200, height = 800;
  std::map<std::string, std::string> text;  // PNG tEXt chunks (e.g. parameters, version)
  // Added by the renderer: fixed axis ranges (NaN = automatic from the data and error bars).
  double x_lo = std::numeric_limits<double>::quiet_NaN(), x_hi = std::numeric_limits<double>::quiet_NaN();
  double y_lo = std::numeric_limits<double>::quiet_NaN(), y_hi = std::numeric_limits<double>::quiet_NaN();
};
void write_plot_png(const PlotSpec& spec, const std::string& path);

// The PNG text chunks that describe a parameter set (added to every picture of a run).
std::map<std::string, std::string> param_chunks(const Params& p);

}  // namespace microbed::render
