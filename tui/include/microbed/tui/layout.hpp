#pragma once
// The dashboard's layout: a pure function of the terminal size, tested without a terminal.
//
//   row 0            status line (N, law, Γ, g, ε/r_c, t_c, time, collisions/s, TC fraction, state)
//   rows 1..R-2      column (left) | space-time strip (top right)
//                                   | observables λ, Z̄, τ_D f (middle right)
//                                   | PDF of v | PDF of r (bottom right)
//   row R-1          message line (last change, "statistics restarted", key hints, UI fps)
//   help overlay     centred over everything when `?` is pressed
namespace microbed::tui {

struct Rect {
  int y = 0, x = 0, h = 0, w = 0;  // top-left corner and size, in cells
  bool empty() const { return h <= 0 || w <= 0; }
  int bottom() const { return y + h; }  // one past the last row
  int right() const { return x + w; }   // one past the last column
  bool contains(const Rect& o) const {
    return o.y >= y && o.x >= x && o.bottom() <= bottom() && o.right() <= right();
  }
  bool overlaps(const Rect& o) const {
    return !(o.x >= right() || x >= o.right() || o.y >= bottom() || y >= o.bottom());
  }
};

inline constexpr int kMinCols = 64;
inline constexpr int kMinRows = 20;

struct Layout {
  int rows = 0, cols = 0;
  bool too_small = false;  // only `message` (the "too small" text) is then meaningful
  int need_rows = kMinRows, need_cols = kMinCols;
  Rect status, column, spacetime, observables, hist_v, hist_r, message, help;
};

Layout layout(int rows, int cols);

}  // namespace microbed::tui
