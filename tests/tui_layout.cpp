// The dashboard's layout is a pure function of the terminal size.
#include <doctest/doctest.h>

#include <cstddef>
#include <vector>

#include "microbed/tui/layout.hpp"

using namespace microbed::tui;

namespace {
std::vector<Rect> panels(const Layout& L) {
  return {L.status, L.column, L.spacetime, L.observables, L.hist_v, L.hist_r, L.message};
}
}  // namespace

TEST_CASE("layout: every size from tiny to huge is either 'too small' or a clean tiling") {
  for (int rows = 0; rows <= 120; rows += (rows < 30 ? 1 : 7)) {
    for (int cols = 0; cols <= 300; cols += (cols < 80 ? 1 : 13)) {
      CAPTURE(rows);
      CAPTURE(cols);
      const Layout L = layout(rows, cols);
      CHECK(L.rows == rows);
      CHECK(L.cols == cols);
      if (rows < kMinRows || cols < kMinCols) {
        CHECK(L.too_small);
        CHECK(L.need_rows == kMinRows);
        CHECK(L.need_cols == kMinCols);
        continue;
      }
      REQUIRE_FALSE(L.too_small);
      const Rect screen{0, 0, rows, cols};
      const auto ps = panels(L);
      long area = 0;
      for (std::size_t i = 0; i < ps.size(); ++i) {
        CHECK_FALSE(ps[i].empty());
        CHECK(screen.contains(ps[i]));
        area += static_cast<long>(ps[i].h) * ps[i].w;
        for (std::size_t j = i + 1; j < ps.size(); ++j) CHECK_FALSE(ps[i].overlaps(ps[j]));
      }
      CHECK(area == static_cast<long>(rows) * cols);  // no gaps either
      // Every boxed panel leaves room inside its border for content.
      CHECK(L.column.w >= 14);
      CHECK(L.spacetime.h >= 5);
      CHECK(L.observables.h >= 6);
      CHECK(L.hist_v.h >= 6);
      CHECK(L.hist_v.w >= 20);
      CHECK(L.hist_r.w >= 20);
      CHECK(L.status.y == 0);
      CHECK(L.message.y == rows - 1);
      CHECK(screen.contains(L.help));
      CHECK(L.help.h >= 18);
    }
  }
}

TEST_CASE("layout: the paper-sized terminal 120x40") {
  const Layout L = layout(40, 120);
  CHECK(L.column.x == 0);
  CHECK(L.column.w == 20);
  CHECK(L.spacetime.x == 20);
  CHECK(L.spacetime.w == 100);
  CHECK(L.spacetime.h == 15);
  CHECK(L.observables.y == L.spacetime.bottom());
  CHECK(L.hist_v.y == L.observables.bottom());
  CHECK(L.hist_r.x == L.hist_v.right());
  CHECK(L.hist_v.bottom() == 39);
}

TEST_CASE("layout: exactly the minimum fits, one less does not") {
  CHECK_FALSE(layout(kMinRows, kMinCols).too_small);
  CHECK(layout(kMinRows - 1, kMinCols).too_small);
  CHECK(layout(kMinRows, kMinCols - 1).too_small);
  CHECK(layout(1, 1).too_small);
  CHECK(layout(-3, -3).too_small);
}
