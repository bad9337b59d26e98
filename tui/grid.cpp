#include "microbed/tui/grid.hpp"

#include <algorithm>

namespace microbed::tui {

namespace {
// Decode the code point starting at s[i]; advance i. Invalid bytes count as one code point.
std::uint32_t decode(std::string_view s, size_t& i) {
  const auto c = static_cast<unsigned char>(s[i]);
  int len = 1;
  std::uint32_t cp = c;
  if (c >= 0xF0) {
    len = 4;
    cp = c & 0x07;
  } else if (c >= 0xE0) {
    len = 3;
    cp = c & 0x0F;
  } else if (c >= 0xC0) {
    len = 2;
    cp = c & 0x1F;
  }
  if (i + static_cast<size_t>(len) > s.size()) len = 1;
  for (int k = 1; k < len; ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
  i += static_cast<size_t>(len);
  return len == 1 ? c : cp;
}
bool combining(std::uint32_t cp) {
  return cp >= 0x300 && cp <= 0x36F;
}
}  // namespace

std::vector<std::string> utf8_cells(std::string_view s) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < s.size()) {
    const size_t start = i;
    const std::uint32_t cp = decode(s, i);
    std::string_view piece = s.substr(start, i - start);
    if (combining(cp) && !out.empty())
      out.back().append(piece);
    else
      out.emplace_back(piece);
  }
  return out;
}

int display_width(std::string_view s) {
  return static_cast<int>(utf8_cells(s).size());
}

int Grid::put(int y, int x, std::string_view s, Color fg, bool bold) {
  if (y < 0 || y >= rows_) return 0;
  int n = 0;
  for (auto& c : utf8_cells(s)) {
    if (x >= cols_) break;
    if (x >= 0) {
      Cell& cell = at(y, x);
      cell.ch = std::move(c);
      cell.fg = fg;
      cell.bold = bold;
      cell.reverse = false;
      ++n;
    }
    ++x;
  }
  return n;
}

void Grid::set(int y, int x, std::string_view glyph, Color fg, bool bold) {
  if (!inside(y, x)) return;
  Cell& c = at(y, x);
  c.ch = std::string(glyph);
  c.fg = fg;
  c.bold = bold;
  c.reverse = false;
}

void Grid::blit(int y, int x, const Grid& g) {
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c)
      if (inside(y + r, x + c)) at(y + r, x + c) = g.at(r, c);
}

std::vector<std::string> Grid::lines() const {
  std::vector<std::string> out(static_cast<size_t>(rows_));
  for (int r = 0; r < rows_; ++r)
    for (int c = 0; c < cols_; ++c) out[static_cast<size_t>(r)] += at(r, c).ch;
  return out;
}

std::string Grid::text() const {
  std::string s;
  for (auto& l : lines()) {
    s += l;
    s += '\n';
  }
  return s;
}

void draw_box(Grid& g, int y, int x, int h, int w, std::string_view title, bool utf8, Color fg) {
  if (h < 2 || w < 2) return;
  const char* hz = utf8 ? "─" : "-";
  const char* vt = utf8 ? "│" : "|";
  for (int c = x + 1; c < x + w - 1; ++c) {
    g.set(y, c, hz, fg);
    g.set(y + h - 1, c, hz, fg);
  }
  for (int r = y + 1; r < y + h - 1; ++r) {
    g.set(r, x, vt, fg);
    g.set(r, x + w - 1, vt, fg);
  }
  g.set(y, x, utf8 ? "┌" : "+", fg);
  g.set(y, x + w - 1, utf8 ? "┐" : "+", fg);
  g.set(y + h - 1, x, utf8 ? "└" : "+", fg);
  g.set(y + h - 1, x + w - 1, utf8 ? "┘" : "+", fg);
  if (!title.empty() && w > 4) {
    // A title too long for the box ends at the last whole word that fits (trailing separators dropped), never
    // mid-word; only a first word longer than the box is clipped.
    auto cells = utf8_cells(title);
    const int room = w - 4;
    if (static_cast<int>(cells.size()) > room) {
      int end = -1;
      for (int k = room; k > 0; --k)
        if (cells[static_cast<size_t>(k)] == " ") {
          end = k;
          break;
        }
      if (end > 0) {
        while (end > 0 &&
               (cells[static_cast<size_t>(end - 1)] == " " || cells[static_cast<size_t>(end - 1)] == "," ||
                cells[static_cast<size_t>(end - 1)] == ":" || cells[static_cast<size_t>(end - 1)] == "(" ||
                cells[static_cast<size_t>(end - 1)] == ";"))
          --end;
        cells.resize(static_cast<size_t>(end));
      }
    }
    int cx = x + 2;
    g.set(y, x + 1, " ", fg);
    for (int k = 0; k < static_cast<int>(cells.size()) && k < room; ++k) g.set(y, cx++, cells[k], fg, true);
    if (cx < x + w - 1) g.set(y, cx, " ", fg);
  }
}

DotCanvas::DotCanvas(int rows, int cols, bool braille)
    : rows_(std::max(rows, 0)),
      cols_(std::max(cols, 0)),
      braille_(braille),
      bits_(static_cast<size_t>(rows_ * cols_), 0),
      color_(bits_.size(), Color::Default),
      prio_(bits_.size(), -1),
      ascii_(bits_.size(), ' ') {}

void DotCanvas::dot(int px, int py, Color fg, int prio, char ascii) {
  if (px < 0 || py < 0 || px >= width_px() || py >= height_px()) return;
  int cx = px, cy = py, bit = 0;
  if (braille_) {
    cx = px / 2;
    cy = py / 4;
    const int dx = px % 2, dy = py % 4;
    // Braille dot numbering: column 0 = dots 1,2,3,7; column 1 = dots 4,5,6,8.
    static constexpr int kBit[2][4] = {{0, 1, 2, 6}, {3, 4, 5, 7}};
    bit = kBit[dx][dy];
  }
  const size_t k = static_cast<size_t>(cy * cols_ + cx);
  bits_[k] |= static_cast<std::uint8_t>(1u << bit);
  if (prio >= prio_[k]) {
    prio_[k] = prio;
    color_[k] = fg;
    ascii_[k] = ascii;
  }
}

Grid DotCanvas::grid() const {
  Grid g(rows_, cols_);
  for (int r = 0; r < rows_; ++r)
    for (int c = 0; c < cols_; ++c) {
      const size_t k = static_cast<size_t>(r * cols_ + c);
      if (!bits_[k]) continue;
      if (braille_) {
        const std::uint32_t cp = 0x2800u + bits_[k];
        std::string s;
        s += static_cast<char>(0xE0 | (cp >> 12));
        s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        s += static_cast<char>(0x80 | (cp & 0x3F));
        g.set(r, c, s, color_[k]);
      } else {
        g.set(r, c, std::string(1, ascii_[k]), color_[k]);
      }
    }
  return g;
}

}  // namespace microbed::tui
