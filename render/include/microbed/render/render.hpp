#pragma once
// The renderer's public API: pure drawing functions of a Snapshot (or of plot data) into PNG files.
// Every function throws std::runtime_error with a one-line message naming the problem (bad size,
// unwritable path, no OSMesa) — commands map that to exit status 2.
#include <map>
#include <string>
#include <vector>

#include "microbed/snapshot.hpp"

namespace microbed::render {

struct FrameOptions {
  int width = 1280, height = 720;
  enum class Scale { Follow, Linear, Log } scale = Scale::Follow;  // height axis of the column
  std::map<std::string, std::string> text;  // extra PNG tEXt chunks (parameters are always added)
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
};
void write_plot_png(const PlotSpec& spec, const std::string& path);

}  // namespace microbed::render
