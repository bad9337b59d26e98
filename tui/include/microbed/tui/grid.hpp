#pragma once
// A terminal-independent cell grid: what every widget draws into. One cell holds one UTF-8 glyph of
// display width 1 (plus any combining marks), a colour and a bold flag. Tests read it back as text;
// the ncurses front end blits it to the screen.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace microbed::tui {

enum class Color : std::uint8_t { Default, Red, Green, Yellow, Blue, Magenta, Cyan, White };

struct Cell {
  std::string ch = " ";
  Color fg = Color::Default;
  bool bold = false;
  bool reverse = false;
};

// Split a UTF-8 string into display cells (combining marks U+0300..U+036F join the previous cell).
std::vector<std::string> utf8_cells(std::string_view s);
// Number of display cells of a UTF-8 string (same rule).
int display_width(std::string_view s);

class Grid {
 public:
  Grid() = default;
  Grid(int rows, int cols) : rows_(rows), cols_(cols), cells_(static_cast<size_t>(rows * cols)) {}
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  bool inside(int y, int x) const { return y >= 0 && y < rows_ && x >= 0 && x < cols_; }
  Cell& at(int y, int x) { return cells_[static_cast<size_t>(y * cols_ + x)]; }
  const Cell& at(int y, int x) const { return cells_[static_cast<size_t>(y * cols_ + x)]; }
  // Put a UTF-8 string at (y, x), clipped to the grid; returns the number of cells written.
  int put(int y, int x, std::string_view s, Color fg = Color::Default, bool bold = false);
  void set(int y, int x, std::string_view glyph, Color fg = Color::Default, bool bold = false);
  // Copy another grid in at (y, x), clipped.
  void blit(int y, int x, const Grid& g);
  // Rows as UTF-8 text (trailing spaces kept so columns line up).
  std::vector<std::string> lines() const;
  std::string text() const;  // lines joined with '\n'

 private:
  int rows_ = 0, cols_ = 0;
  std::vector<Cell> cells_;
};

// A box border with a title in the top edge (Unicode box drawing when utf8, else + - |).
// A box with `title` on its top edge; a title longer than the box ends at its last whole word that fits.
void draw_box(Grid& g, int y, int x, int h, int w, std::string_view title, bool utf8,
              Color fg = Color::Default);

// Braille sub-cell canvas: each cell holds 2x4 dots (U+2800 block). ASCII fallback: one dot per
// cell (a character per cell, 'o' for a dot), chosen at render time.
class DotCanvas {
 public:
  DotCanvas(int rows, int cols, bool braille);
  int width_px() const { return cols_ * (braille_ ? 2 : 1); }
  int height_px() const { return rows_ * (braille_ ? 4 : 1); }
  // (px, py) with py = 0 at the top. Out-of-range dots are ignored. `fg` colours the whole cell
  // (the highest-priority colour set in a cell wins: later calls with prio >= current).
  void dot(int px, int py, Color fg = Color::Default, int prio = 0, char ascii = 'o');
  Grid grid() const;

 private:
  int rows_, cols_;
  bool braille_;
  std::vector<std::uint8_t> bits_;
  std::vector<Color> color_;
  std::vector<int> prio_;
  std::vector<char> ascii_;
};

}  // namespace microbed::tui
