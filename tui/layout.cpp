#include "microbed/tui/layout.hpp"

#include <algorithm>

namespace microbed::tui {

Layout layout(int rows, int cols) {
  Layout L;
  L.rows = std::max(rows, 0);
  L.cols = std::max(cols, 0);
  if (L.rows < kMinRows || L.cols < kMinCols) {
    L.too_small = true;
    L.message = Rect{0, 0, L.rows, L.cols};
    return L;
  }
  L.status = Rect{0, 0, 1, L.cols};
  L.message = Rect{L.rows - 1, 0, 1, L.cols};
  const int body_y = 1, body_h = L.rows - 2;
  // The column: a narrow panel on the left, wide enough for a height axis and the rods.
  const int col_w = std::clamp(L.cols / 6, 14, 26);
  L.column = Rect{body_y, 0, body_h, col_w};
  const int rx = col_w, rw = L.cols - col_w;
  // Right side: space-time ~40 %, observables ~30 %, histograms the rest (each at least 6 rows).
  int st_h = std::max(6, body_h * 2 / 5);
  int obs_h = std::max(6, body_h * 3 / 10);
  int hist_h = body_h - st_h - obs_h;
  if (hist_h < 6) {  // only possible near the minimum size: take the rows back from the strip
    st_h -= 6 - hist_h;
    hist_h = 6;
  }
  L.spacetime = Rect{body_y, rx, st_h, rw};
  L.observables = Rect{body_y + st_h, rx, obs_h, rw};
  const int hy = body_y + st_h + obs_h;
  const int hv_w = rw / 2;
  L.hist_v = Rect{hy, rx, hist_h, hv_w};
  L.hist_r = Rect{hy, rx + hv_w, hist_h, rw - hv_w};
  // Help overlay: centred, up to 80 x 30 (the whole height on a short terminal: every key fits).
  const int hw = std::min(L.cols, 80), hh = std::min(L.rows, 30);
  L.help = Rect{(L.rows - hh) / 2, (L.cols - hw) / 2, hh, hw};
  return L;
}

}  // namespace microbed::tui
