#pragma once
// The renderer's public API: pure drawing functions of a Snapshot (or of plot data) into PNG files.
// Every function throws std::runtime_error with a one-line message naming the problem (bad size,
// unwritable path, no OSMesa) — commands map that to exit status 2.
#include <cstdint>
#include <filesystem>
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
  double view_top_d = 0;    // > 0: top of the view in d (z/d for follow/linear, (z+A0)/d for log)
  double v_max = 0;         // colour scale ±v_max in m/s; 0 = automatic (2·A0·ω, rounded up)
  int samples = 0;          // MSAA samples (0 = off: a frame is axis-aligned; 4 for smoother edges)
  int png_compression = 1;  // zlib level 0..9
  // A comparison panel: its title (the law) drawn in `label_rgb` (0xRRGGBB) instead of the frame's title.
  std::string label;
  std::uint32_t label_rgb = 0xffffff;
};
// One column frame: rods coloured by velocity with a colour bar, the plate, a height scale in d, and a
// text overlay (t in cycles, Γ, g, law, N, running λ). Written atomically.
void write_column_png(const Snapshot& s, const std::string& path, const FrameOptions& opt = {});

// Space-time data: rod heights (m) and the plate (m) at a sequence of times (cycles).
struct SpaceTime {
  Params params;
  std::vector<double> t_cycles;        // size T
  std::vector<double> plate_z;         // size T
  std::vector<std::vector<double>> z;  // T rows of N heights
  std::vector<std::vector<double>> v;  // T rows of N velocities (may be empty)
};
struct SpaceTimeOptions {
  int width = 1280, height = 720;
  bool colour_by_velocity = false;  // else one colour per rod
  bool log_height = false;
  std::map<std::string, std::string> text;  // extra PNG tEXt chunks (added by the renderer)
  // A comparison panel: the title's law in `label_rgb` (0xRRGGBB); z_top_d > 0 fixes the top of the height
  // axis (z/d, or (z+A0)/d with log_height) so stacked panels share one scale.
  std::string label;
  std::uint32_t label_rgb = 0xffffff;
  double z_top_d = 0;
};
void write_spacetime_png(const SpaceTime& st, const std::string& path, const SpaceTimeOptions& opt = {});

// The paper's comparison: the same column under several laws. The colour of each law, the same in every
// picture (the law table's rgb; the dashboard's is its term_colour).
std::uint32_t law_rgb(Law law);
// One frame with a panel per law side by side (opt.width is the whole frame, each panel width/K), each with
// its colour bar and overlay (clock, Γ, g, its running λ). labels[i] names snaps[i]'s law. Written
// atomically; the PNG's text chunks name every law and its parameters.
void write_compare_png(const std::vector<Snapshot>& snaps, const std::vector<std::string>& labels,
                       const std::string& path, const FrameOptions& opt = {});
// One PNG with the laws' space-time panels stacked on a shared time axis and one height scale
// (opt.height is the whole picture).
void write_compare_spacetime_png(const std::vector<SpaceTime>& st, const std::vector<std::string>& labels,
                                 const std::string& path, const SpaceTimeOptions& opt = {});

// Movies through ffmpeg. have_ffmpeg(): ffmpeg is on PATH. mp4_from_frames(): dir/frame_%06d.png as an H.264
// video at `fps` (yuv420p, padded to even sizes), written to a temporary name beside `target` and renamed;
// returns "" on success, else what failed (nothing is left behind).
bool have_ffmpeg();
std::string mp4_from_frames(const std::filesystem::path& dir, int fps, const std::filesystem::path& target);
// The temporary name a video is written to before its rename (beside the target, hidden).
std::filesystem::path video_temp_name(const std::filesystem::path& target);
// The ffmpeg command line of both: `input` (the input options, up to and including -i), then the H.264 mp4
// options (yuv420p, padded to even sizes) and `out`.
std::string ffmpeg_mp4_command(const std::string& input, const std::filesystem::path& out);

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
