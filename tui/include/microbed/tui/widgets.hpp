#pragma once
// The dashboard's panels as pure functions: data in, a Grid of cells out. No terminal involved, so
// tests can read every panel as text.
#include <string>
#include <vector>

#include "microbed/tui/frame.hpp"
#include "microbed/tui/grid.hpp"

namespace microbed::tui {

enum class HeightScale { Follow, Fixed, Log };
const char* height_scale_name(HeightScale s);

struct Style {
  bool utf8 = true;    // braille, block elements, box drawing, Greek letters
  bool colour = true;  // colour hints (the blitter drops them on monochrome terminals)
};

// Height mapping shared by the column and the space-time strip: z (m) -> fraction 0 (bottom) .. 1.
struct HeightMap {
  HeightScale scale = HeightScale::Follow;
  double lo = 0, hi = 1;  // m (for Log: lo is the reference, hi the top)
  double frac(double z) const;
  double inverse(double f) const;  // fraction -> z (m)
};
// The range to show: from just below the plate's lowest point to above the top rod (`top_m` is the
// UI's smoothed or running maximum, m).
HeightMap height_map(const Params& p, HeightScale s, double top_m);

// Column panel (inside size h x w, no border): height axis in units of d, the plate, the rods
// coloured by velocity (red up, blue down); several rods in one cell show their count.
Grid draw_column(const Snapshot& s, const HeightMap& hm, int h, int w, const Style& st);

// Space-time strip: heights of every rod (and the plate) against time, newest at the right, one
// horizontal dot per sample. Braille (2x4 dots per cell) when utf8, else one character per cell.
Grid draw_spacetime(const std::vector<TraceSample>& trace, const HeightMap& hm, int h, int w, const Style& st,
                    Color rods = Color::Cyan);

// The running observables the dashboard plots.
enum class Observable { Lambda, Zbar, TauDf };
inline constexpr Observable kPlottedObservables[] = {Observable::Lambda, Observable::Zbar, Observable::TauDf};
double observable_value(const SeriesPoint& p, Observable which);
double observable_error(const SeriesPoint& p, Observable which);  // its error bar
std::string observable_name(Observable which, bool utf8);         // "λ" / "lambda", ...

// One observable as a labelled time series: a header line "name value ± err" and a line plot below
// it with its y-range.
Grid draw_series(const std::vector<SeriesPoint>& series, Observable which, int h, int w, const Style& st);
// The plot part of draw_series (no header): y range on a left gutter, one line per series in its colour,
// all on one time axis and one y range (the compare mode's overlay).
struct SeriesLine {
  const std::vector<SeriesPoint>* series;
  Color colour;
};
Grid draw_series_plot(const std::vector<SeriesLine>& lines, Observable which, int h, int w, const Style& st);
// All three observables stacked (or side by side when the panel is wide and short).
Grid draw_observables(const std::vector<SeriesPoint>& series, int h, int w, const Style& st);

// The PDF of h resampled onto n equal columns over [lo, hi] (each column's density by overlap with the bins,
// normalised by all of h's counts); zeros when h is empty.
std::vector<double> density_columns(const Histogram& h, double lo, double hi, int n);
// A histogram as vertical bars (1/8-cell blocks when utf8, '#' otherwise), resampled to the width;
// `mark` (if finite) is drawn as a '|' column; the bottom line labels the range.
// x_lo/x_hi restrict the range shown (NaN = the histogram's range).
Grid draw_histogram(const Histogram& hgm, int h, int w, const Style& st, double mark, double x_lo,
                    double x_hi, const std::string& label);
// The r range worth showing: from the lowest occupied bin (rounded down to 0.05) to 1.
void r_view_range(const Histogram& hgm, double& lo, double& hi);
// The v range worth showing: symmetric about 0, out to the farthest occupied bin edge rounded up to a
// twentieth of the histogram's range (the automatic range starts at ±10 A0ω, wide enough for the paper's
// laws' tails, so the occupied part would otherwise fill only the middle of the panel). Never wider than the
// histogram.
void v_view_range(const Histogram& hgm, double& lo, double& hi);

// The status line. With `width` > 0 it fits that many cells: it first shortens its parts ("Γ=10",
// "1.2M/s", "RUNNING") and its separators, then leaves parts out, keeping longest, in this order, the run
// state, t, the TC share and the collision rate.
std::string status_text(const Frame& f, bool utf8, int width = 0);
// One part of a status line: its full and its short text, and its rank (0 = the last to be left out).
struct StatusPart {
  std::string full, brief;
  int rank = 0;
};
// The parts joined to fit `width` cells (0 = no limit), as status_text describes.
std::string fit_status(const std::vector<StatusPart>& parts, int width, bool utf8);
// Its last part: ERROR, PAUSED or RUNNING and the speed, and the recording's frames.
std::string status_state(const Frame& f, bool utf8);
// Short form of g_scale: "1", "1e-2", ...
std::string g_label(double g_scale);
// Keys and what they do, one per line ("key  description"); the help overlay shows them all.
const std::vector<std::pair<std::string, std::string>>& key_help();
Grid draw_help(int h, int w, const Style& st);
// "terminal too small: need W×H" screen.
Grid draw_too_small(int rows, int cols, int need_rows, int need_cols, bool utf8);

// Compact number formatting (3 significant digits, k/M suffixes for counts).
std::string fmt_count(double x);
std::string fmt_num(double x, int sig = 3);

}  // namespace microbed::tui
