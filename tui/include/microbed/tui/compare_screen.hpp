#pragma once
// The dashboard in compare mode (`explore --compare LAWS`): the same column under 2-4 laws, side by side.
// Pure functions of the frame and the terminal size, like the single-column screen.
//
// Full layout (at least kCompareFullCols x compare_full_rows(K)):
//   row 0        status line: Γ, g, N, t, collisions/s per law, state
//   left         one column panel per law, side by side, titled with the law in its colour
//   right        space-time strips stacked per law | a table: λ, Z̄, τ_D f ± errors and ratios to the
//                first law | running λ, Z̄, τ_D f overlaid in the laws' colours | PDFs of v and r overlaid
//   last row     message line
// Compact layout (smaller terminals, at least kCompareMinCols x (2 + 3K)): one block per law — its numbers
// on one line and a mini space-time strip — and a notice that the layout is compact. Below that, the
// too-small notice.
#include <vector>

#include "microbed/tui/frame.hpp"
#include "microbed/tui/grid.hpp"
#include "microbed/tui/layout.hpp"
#include "microbed/tui/widgets.hpp"

namespace microbed::tui {

inline constexpr int kCompareFullCols = 100, kCompareMinCols = 60;
// Rows the full layout needs for K laws: 30 for two, 4 more per law from three on (each law's strip and
// table row).
constexpr int compare_full_rows(int k) {
  return 4 * k + 22 > 30 ? 4 * k + 22 : 30;
}

struct CompareLayout {
  int rows = 0, cols = 0, k = 0;
  bool too_small = false, compact = false;
  int need_rows = 0, need_cols = 0;  // for the too-small notice
  Rect status, message, help;
  std::vector<Rect> column;          // full: one per law
  Rect spacetime;                    // full: the stacked strips (one box)
  Rect table, plot, hist_v, hist_r;  // full
  std::vector<Rect> block;           // compact: one per law
};
CompareLayout compare_layout(int rows, int cols, int k);

// The terminal colour of a law (the law table's term_colour).
Color law_colour(Law law);

// A ratio a/b with the error of independent a and b.
struct Ratio {
  double value = 0, err = 0;
};
Ratio ratio_of(double a, double ea, double b, double eb);

// The table of the comparison: one row per law, λ, Z̄, τ_D f with errors and their ratios to the first law.
Grid draw_compare_table(const std::vector<ColumnFrame>& cols, int selected, int h, int w, const Style& st);
// One observable of every law as overlaid line plots in the laws' colours (header: each law's value).
Grid draw_series_overlay(const std::vector<ColumnFrame>& cols, Observable which, int h, int w,
                         const Style& st);
// PDFs overlaid as dot curves in the laws' colours over [lo, hi], with a legend line.
Grid draw_histogram_overlay(const std::vector<const Histogram*>& hs, const std::vector<Color>& colours,
                            const std::vector<std::string>& names, int h, int w, const Style& st, double lo,
                            double hi);
std::string compare_status_text(const Frame& f, bool utf8, int width = 0);  // fits width as status_text

struct ScreenState;
Grid compose_compare_screen(const Frame& f, int rows, int cols, const ScreenState& s, const Style& st);

}  // namespace microbed::tui
