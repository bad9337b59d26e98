// Widgets render text from hand-made data: no terminal involved.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "microbed/tui/app.hpp"
#include "microbed/tui/grid.hpp"
#include "microbed/tui/layout.hpp"
#include "microbed/tui/screen.hpp"
#include "microbed/tui/widgets.hpp"

using namespace microbed;
using namespace microbed::tui;

namespace {
bool all_ascii(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return static_cast<unsigned char>(c) < 0x80; });
}
int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}
// A column of N rods: a resting stack of `stacked` rods on the plate and the rest spread above.
Snapshot column_snapshot(int n, int stacked) {
  Snapshot s;
  s.params.n = n;
  s.plate_z = 0;
  for (int i = 0; i < n; ++i) {
    const double z = i < stacked ? (i + 0.5) * kD : (i + 0.5) * kD + (i - stacked + 1) * 3 * kD;
    s.z.push_back(z);
    s.v.push_back(i % 2 ? 0.05 : -0.05);
  }
  return s;
}
Frame sample_frame() {
  Frame f;
  f.snap = column_snapshot(10, 3);
  f.snap.params.gamma = 12.5;
  f.snap.t_cycles = 42.25;
  f.snap.collisions_per_s = 1.5e6;
  f.tc_fraction = 0.02;
  f.speed = 5;
  f.snap.v_hist = Histogram(-0.2, 0.2, 40);
  f.snap.r_hist = Histogram(0.0, 1.0, 200);
  for (int k = 0; k < 1000; ++k) {
    f.snap.v_hist.counts[static_cast<size_t>(20 + (k % 7) - 3)] += 1;
    f.snap.r_hist.counts[static_cast<size_t>(188 + k % 11)] += 1;
  }
  f.snap.v_hist.total = f.snap.r_hist.total = 1000;
  for (int k = 0; k < 50; ++k) {
    TraceSample t;
    t.t_cycles = k * 0.1;
    t.plate_z = kD * std::sin(2 * kPi * t.t_cycles);
    t.z = f.snap.z;
    f.trace.push_back(t);
    f.series.push_back({k * 0.1, 1.0 + 0.01 * k, 0.05, 0.5, 0.02, 3.0, 0.25});
    f.series.back().err_known = true;  // and err_factor 1: the correlation check trusts the error bars
  }
  f.snap.samples = 50;
  return f;
}
}  // namespace

TEST_CASE("grid: UTF-8 cells, combining marks, clipping") {
  CHECK(display_width("abc") == 3);
  CHECK(display_width("Γ=1") == 3);
  CHECK(display_width("Z̄") == 1);  // Z + U+0304 is one cell
  CHECK(utf8_cells("λ±")[1] == "±");
  Grid g(2, 5);
  CHECK(g.put(0, 3, "Γ=10") == 2);  // clipped at the right edge
  CHECK(g.lines()[0] == "   Γ=");
  CHECK(g.put(5, 0, "x") == 0);  // outside
  g.put(1, -1, "abc");
  CHECK(g.lines()[1] == "bc   ");
}

TEST_CASE("braille canvas: dots map to the right bits, ASCII fallback is one char per cell") {
  DotCanvas b(1, 2, true);
  CHECK(b.width_px() == 4);
  CHECK(b.height_px() == 4);
  b.dot(0, 0);  // dot 1 -> U+2801
  b.dot(3, 3);  // second cell, dot 8 -> U+2880
  const auto l = b.grid().lines()[0];
  CHECK(l == "\u2801\u2880");
  b.dot(-1, 0);
  b.dot(4, 0);  // ignored
  CHECK(b.grid().lines()[0] == "\u2801\u2880");
  DotCanvas a(2, 3, false);
  a.dot(1, 1, Color::Cyan, 0, 'o');
  CHECK(a.grid().lines() == std::vector<std::string>{"   ", " o "});
}

TEST_CASE("box: title in the top edge, ASCII and Unicode") {
  Grid g(3, 12);
  draw_box(g, 0, 0, 3, 12, "column", false);
  CHECK(g.lines()[0] == "+ column --+");
  CHECK(g.lines()[1] == "|          |");
  CHECK(g.lines()[2] == "+----------+");
  Grid u(3, 8);
  draw_box(u, 0, 0, 3, 8, "a very long title", true);
  CHECK(u.lines()[0] == "┌ a ───┐");  // too long: it ends at its last whole word that fits
}

TEST_CASE("column: the plate, every rod, counts when rods share a cell") {
  const Snapshot s = column_snapshot(10, 3);
  const HeightMap hm = height_map(s.params, HeightScale::Follow, s.z.back());
  CHECK(hm.lo < -s.params.a0_m());
  CHECK(hm.hi > s.z.back());
  for (bool utf8 : {true, false}) {
    const Grid g = draw_column(s, hm, 30, 16, Style{utf8, true});
    const std::string t = g.text();
    MESSAGE("\n" << t);
    CHECK(count(t, utf8 ? "▀" : "=") == 10);  // the plate row across the rod area
    // The 7 free rods each get their own row, the 3 stacked rods share at most 2 rows with a count.
    const std::string rod = utf8 ? "█" : "#";
    int rows_with_rods = 0;
    for (const auto& line : g.lines())
      if (line.find(rod) != std::string::npos) ++rows_with_rods;
    CHECK(rows_with_rods >= 8);
    CHECK(rows_with_rods <= 10);
    if (!utf8) CHECK(all_ascii(t));
  }
}

TEST_CASE("column: log scale keeps a tall column on screen") {
  Snapshot s = column_snapshot(5, 0);
  s.z.back() = 500 * kD;  // one rod far above
  const HeightMap lin = height_map(s.params, HeightScale::Follow, s.z.back());
  const HeightMap lg = height_map(s.params, HeightScale::Log, s.z.back());
  CHECK(lg.frac(s.z.back()) > 0.99);
  CHECK(lin.frac(s.z.back()) > 0.99);
  // In log scale the low rods are spread over much more of the panel.
  CHECK(lg.frac(s.z[1]) > 5 * lin.frac(s.z[1]));
  CHECK(lg.inverse(lg.frac(0.123)) == doctest::Approx(0.123));
  CHECK(lin.inverse(lin.frac(0.123)) == doctest::Approx(0.123));
}

TEST_CASE("space-time: newest sample at the right edge, plate and rods drawn") {
  Frame f = sample_frame();
  for (auto& t : f.trace)
    for (double& z : t.z) z += 10 * kD;  // lift the rods off the plate's rows
  const HeightMap hm = height_map(f.snap.params, HeightScale::Fixed, f.trace.back().z.back());
  const Grid b = draw_spacetime(f.trace, hm, 8, 40, Style{true, true});
  const Grid a = draw_spacetime(f.trace, hm, 8, 40, Style{false, true});
  MESSAGE("\n" << b.text() << a.text());
  // 50 samples on 80 braille columns: the left 15 cells are empty, the right edge is drawn.
  for (const auto& line : b.lines()) CHECK(line.substr(0, 15) == std::string(15, ' '));
  bool right_edge = false;
  for (int r = 0; r < 8; ++r) right_edge |= b.at(r, 39).ch != " ";
  CHECK(right_edge);
  const std::string at = a.text();
  CHECK(all_ascii(at));
  CHECK(count(at, "~") > 0);  // the plate
  CHECK(count(at, "o") > 0);  // rods
  // Empty trace: an empty panel, no crash.
  for (const auto& line : draw_spacetime({}, hm, 5, 10, Style{}).lines()) CHECK(line == std::string(10, ' '));
}

TEST_CASE("observables: labels with value and error, plot range") {
  Frame f = sample_frame();
  const Grid g = draw_observables(f.series, 12, 60, Style{true, true});
  const std::string t = g.text();
  MESSAGE("\n" << t);
  CHECK(t.find("λ = 1.49 ± 0.05") != std::string::npos);
  CHECK(t.find("Z̄ = 0.5 ± 0.02") != std::string::npos);
  CHECK(t.find("τ_D f = 3 ± 0.25") != std::string::npos);
  CHECK(t.find("1.49") != std::string::npos);  // y max of λ
  CHECK(t.find("t = 0.0 .. 4.9 cyc") != std::string::npos);
  // Tiny values still fit the y gutter.
  std::vector<SeriesPoint> tiny = {{0, 1e-16, 0, 1, 0, 1, 0}, {1, 3e-16, 0, 1, 0, 1, 0}};
  const Grid gt = draw_series(tiny, Observable::Lambda, 6, 40, Style{false, false});
  MESSAGE("\n" << gt.text());
  CHECK(gt.lines()[1].substr(0, 8) == "3.0e-16|");
  CHECK(gt.lines()[5].substr(0, 8) == "1.0e-16|");
  const std::string a = draw_observables(f.series, 12, 60, Style{false, false}).text();
  CHECK(all_ascii(a));
  CHECK(a.find("lambda = 1.49 +- 0.05") != std::string::npos);
  // Short panel: side by side.
  const std::string s = draw_observables(f.series, 4, 90, Style{false, false}).text();
  CHECK(s.substr(0, s.find('\n')).find("lambda") != std::string::npos);
  CHECK(s.substr(0, s.find('\n')).find("tauD*f") != std::string::npos);
  // No samples yet.
  CHECK(draw_series({}, Observable::Lambda, 6, 40, Style{false, false}).text().find("lambda = n/a") !=
        std::string::npos);
}

TEST_CASE("series header: λ's and Z̄'s error bars shown only once the correlation check trusts them") {
  std::vector<SeriesPoint> s(3);
  for (std::size_t k = 0; k < s.size(); ++k) {
    s[k].t_cycles = static_cast<double>(k);
    s[k].lambda = 4.7, s[k].lambda_err = 0.05, s[k].zbar = 2.2, s[k].zbar_err = 0.02, s[k].tau_d_f = 11;
    s[k].tau_d_f_err = 0.4;
  }
  const Style st{false, false};
  const auto head = [&](Observable o) { return draw_series(s, o, 6, 60, st).lines()[0]; };
  // Before the check can be made (err_known false): no error bar for λ or Z̄, the caveat in words.
  CHECK(head(Observable::Lambda).find("lambda = 4.7 (error not yet reliable)") != std::string::npos);
  s.back().err_known = true;
  s.back().err_factor = 2.94;
  CHECK(head(Observable::Lambda).find("lambda = 4.7 (error not yet reliable)") != std::string::npos);
  CHECK(head(Observable::Zbar).find("(error not yet reliable)") != std::string::npos);
  CHECK(head(Observable::Zbar).find("+-") == std::string::npos);
  CHECK(head(Observable::TauDf).find("+- 0.4") != std::string::npos);  // τ_D f's paired error: always shown
  CHECK(head(Observable::TauDf).find("reliable") == std::string::npos);
  s.back().err_factor = 1.2;  // below the warning threshold
  CHECK(head(Observable::Lambda).find("lambda = 4.7 +- 0.05") != std::string::npos);
  CHECK(head(Observable::Lambda).find("reliable") == std::string::npos);
}

TEST_CASE("histogram: the v view range is symmetric, out to the farthest occupied bin, in twentieths") {
  Histogram h(-1.0, 1.0, 200);  // twentieths of the range: 0.1
  double lo = 0, hi = 0;
  v_view_range(h, lo, hi);  // empty: the whole range
  CHECK(lo == -1.0);
  CHECK(hi == 1.0);
  h.add(-0.23);
  h.add(0.05);
  v_view_range(h, lo, hi);  // farthest occupied edge |-0.23| -> 0.3
  CHECK(lo == doctest::Approx(-0.3));
  CHECK(hi == doctest::Approx(0.3));
  h.add(0.31);  // bin [0.31, 0.32): edge 0.32 -> 0.4
  v_view_range(h, lo, hi);
  CHECK(hi == doctest::Approx(0.4));
  CHECK(lo == doctest::Approx(-0.4));
  h.add(0.999);  // the last bin: the whole range, not wider
  v_view_range(h, lo, hi);
  CHECK(lo == doctest::Approx(-1.0));
  CHECK(hi == doctest::Approx(1.0));
  Histogram tiny(-1.0, 1.0, 200);
  tiny.add(0.001);  // never narrower than one twentieth
  v_view_range(tiny, lo, hi);
  CHECK(hi == doctest::Approx(0.1));
}

TEST_CASE("histogram: bars, the CRC mark, the range, no data") {
  Frame f = sample_frame();
  double lo = 0, hi = 0;
  r_view_range(f.snap.r_hist, lo, hi);
  CHECK(lo == doctest::Approx(0.9));
  CHECK(hi == doctest::Approx(1.0));
  const Grid g = draw_histogram(f.snap.r_hist, 8, 40, Style{true, true}, 0.92, lo, hi, "");
  const std::string t = g.text();
  MESSAGE("\n" << t);
  CHECK(count(t, "█") > 10);
  CHECK(t.find("peak") != std::string::npos);
  CHECK(g.lines().back().find("0.9") == 0);
  CHECK(g.lines().back().find("0.92") != std::string::npos);
  // The mark column: 0.92 in [0.9, 1] over 40 columns is column 8.
  int marks = 0;
  for (int r = 1; r < 7; ++r) marks += g.at(r, 8).ch == "│";
  CHECK(marks >= 5);
  CHECK(g.at(3, 8).fg == Color::Red);
  // A bar under the mark turns red.
  const Grid g2 = draw_histogram(f.snap.r_hist, 8, 40, Style{true, true}, 0.95, lo, hi, "");
  CHECK(g2.at(6, 20).ch == "█");
  CHECK(g2.at(6, 20).fg == Color::Red);
  CHECK(g2.at(6, 21).fg == Color::Green);
  // Nothing occupied between 0.9 and 0.92: bars start right of the mark.
  for (int r = 1; r < 7; ++r) CHECK(g.at(r, 3).ch == " ");
  const std::string a = draw_histogram(f.snap.v_hist, 8, 40, Style{false, false}, 0.0, NAN, NAN, "").text();
  CHECK(all_ascii(a));
  CHECK(count(a, "#") > 5);
  Histogram empty(0, 1, 10);
  CHECK(draw_histogram(empty, 6, 30, Style{}, 0.5, NAN, NAN, "").text().find("(no data)") !=
        std::string::npos);
}

TEST_CASE("status line: every field, Unicode and ASCII") {
  Frame f = sample_frame();
  const std::string u = status_text(f, true);
  CHECK(u.find("N=10") != std::string::npos);
  CHECK(u.find("vdrc ε=0.920") != std::string::npos);
  CHECK(u.find("Γ=12.50") != std::string::npos);
  CHECK(u.find("g=1e-4 g0") != std::string::npos);
  CHECK(u.find("tc=1.0e-05s") != std::string::npos);
  CHECK(u.find("t=42.2 cyc") != std::string::npos);
  CHECK(u.find("1.50M coll/s") != std::string::npos);
  CHECK(u.find("TC 2.0%") != std::string::npos);
  CHECK(u.find("RUNNING 5 cyc/s") != std::string::npos);
  f.paused = true;
  f.snap.params.law = Law::Crc;
  f.snap.params.g_scale = 1.0;
  f.tc_fraction = 0.5;
  const std::string a = status_text(f, false);
  CHECK(all_ascii(a));
  CHECK(a.find("crc r_c=0.920") != std::string::npos);
  CHECK(a.find("G=12.50") != std::string::npos);
  CHECK(a.find("g=1 g0") != std::string::npos);
  CHECK(a.find("TC 50.0%!") != std::string::npos);
  CHECK(a.find("PAUSED") != std::string::npos);
  f.speed = 0;
  f.paused = false;
  CHECK(status_text(f, false).find("RUNNING max") != std::string::npos);
  // A measured law: the table's file name (not its folder) and its rows.
  f.snap.params.law = Law::Table;
  f.snap.params.r_table = "/data/drops/steel-on-steel.csv";
  f.snap.params.r_table_v = {0.01, 0.1, 1};
  f.snap.params.r_table_r = {0.95, 0.9, 0.8};
  CHECK(status_text(f, false).find("table steel-on-steel.csv (3 rows)") != std::string::npos);
}

TEST_CASE(
    "status line at 80 columns and less: the run state, t, the TC share and the rate kept, in that order") {
  Frame f = sample_frame();
  f.snap.t_cycles = 12345.6;
  f.snap.collisions_per_s = 1.2e6;
  const std::string wide = status_text(f, true);
  REQUIRE(display_width(wide) > 79);  // the full line does not fit 80 columns (80 less the leading space)
  for (const bool paused : {false, true}) {
    f.paused = paused;
    const std::string state = paused ? "PAUSED" : "RUNNING";
    for (const int w : {79, 60, 40, 30}) {
      INFO("width " << w << " " << state);
      const std::string s = status_text(f, true, w);
      CHECK(display_width(s) <= w);
      CHECK(s.find(state) != std::string::npos);
      CHECK(s.find("t=12345.6 cyc") != std::string::npos);
      CHECK(s.find("TC 2.0%") != std::string::npos);                    // state, t and TC: 29 cells
      if (w >= 60) CHECK(s.find("1.20M coll/s") != std::string::npos);  // and the rate: 42 cells
    }
    // Room for everything: the full texts, as without a width.
    CHECK(status_text(f, true, 200) == status_text(f, true));
  }
  // At 79 cells the parameters are shortened, not cut: Γ, g and the law are still there.
  f.paused = false;
  const std::string s79 = status_text(f, true, 79);
  CHECK(s79.find("Γ=12.5") != std::string::npos);
  CHECK(s79.find("g=1e-4") != std::string::npos);
  CHECK(s79.find("vdrc") != std::string::npos);
  // fit_status leaves parts out from the highest rank down; rank 0 stays even when nothing fits.
  const std::vector<StatusPart> parts = {{"aaaa", "aa", 2}, {"bbbb", "bb", 1}, {"STATE", "STATE", 0}};
  CHECK(fit_status(parts, 0, false) == "aaaa | bbbb | STATE");
  CHECK(fit_status(parts, 12, false) == "aa|bb|STATE");
  CHECK(fit_status(parts, 8, false) == "bb|STATE");
  CHECK(fit_status(parts, 3, false) == "STATE");
}

TEST_CASE("help lists every key the key map knows") {
  const Grid h = draw_help(30, 80, Style{false, false});
  const std::string t = h.text();
  MESSAGE("\n" << t);
  std::set<int> mapped;
  for (int ch = 32; ch < 127; ++ch)
    if (map_key(ch).action != UiAction::None) mapped.insert(ch);
  for (int ch : {kKeyUp, kKeyDown, kKeyPgUp, kKeyPgDn}) CHECK(map_key(ch).action == UiAction::Command);
  std::string keys;
  for (const auto& [k, what] : key_help()) keys += " " + k + " ";
  for (int ch : mapped) {
    CAPTURE(static_cast<char>(ch));
    const std::string one(1, static_cast<char>(ch));
    const bool listed = keys.find(" " + one + " ") != std::string::npos ||
                        (ch == ' ' && keys.find("space") != std::string::npos) ||
                        (ch == '=' && keys.find(" + ") != std::string::npos) ||
                        (ch == '_' && keys.find(" - ") != std::string::npos) ||
                        (ch == 'Q' && keys.find(" q ") != std::string::npos) ||
                        (ch == '.' && keys.find(" . c ") != std::string::npos) ||
                        (ch == 'c' && keys.find(" . c ") != std::string::npos);
    CHECK(listed);
  }
  for (const auto& [k, what] : key_help()) CHECK(t.find(what) != std::string::npos);
  // At the minimum terminal size every key is still listed in full.
  const Layout L = layout(kMinRows, kMinCols);
  const std::string small = draw_help(L.help.h, L.help.w, Style{true, true}).text();
  MESSAGE("\n" << small);
  for (const auto& [k, what] : key_help()) CHECK(small.find(what) != std::string::npos);
}

TEST_CASE("key map: the commands and their directions") {
  CHECK(map_key(']').cmd.kind == Cmd::Gamma);
  CHECK(map_key(']').cmd.value == 1.0);
  CHECK(map_key('-').cmd.value == -0.1);
  CHECK(map_key('g').cmd.kind == Cmd::GScale);
  CHECK(map_key('N').cmd.value == 1);
  CHECK(map_key('n').cmd.value == -1);
  CHECK(map_key('q').action == UiAction::Quit);
  CHECK(map_key('?').action == UiAction::Help);
  CHECK(map_key('Z').action == UiAction::None);
}

TEST_CASE("key map: T and t multiply t_c by 10 and by 1/10, so T then t gives back the t_c in force") {
  // The Simulator multiplies the t_c in force by the key's value (docs/TUI.md: "t_c × 10 / ÷ 10").
  CHECK(map_key('T').action == UiAction::Command);
  CHECK(map_key('T').cmd.kind == Cmd::Tc);
  CHECK(map_key('t').cmd.kind == Cmd::Tc);
  CHECK(map_key('T').cmd.value == 10.0);
  // 10 · 0.1 rounds to 1 in binary: 0.1's representation error (5.6e-18) is below half an ulp of 1.
  CHECK(map_key('T').cmd.value * map_key('t').cmd.value == 1.0);
}

TEST_CASE("too small screen names the needed size and how to quit") {
  const std::string t = draw_too_small(10, 40, 20, 64, true).text();
  MESSAGE("\n" << t);
  CHECK(t.find("terminal too small: need 64×20") != std::string::npos);
  CHECK(t.find("have 40×10") != std::string::npos);
  CHECK(t.find("q to quit") != std::string::npos);
  CHECK(draw_too_small(1, 10, 20, 64, false).text().find("terminal") != std::string::npos);
  CHECK(draw_too_small(0, 0, 20, 64, false).rows() == 0);
}

TEST_CASE("whole screen: panels, status, message, help overlay, too small") {
  Frame f = sample_frame();
  f.message = "Gamma -> 12.50 - statistics restarted at t=40.0 cyc";
  ScreenState ss;
  track_heights(ss, f);
  ss.message = f.message;
  ss.fps = 30;
  for (bool utf8 : {true, false}) {
    const Grid g = compose_screen(f, 40, 120, ss, Style{utf8, true});
    const std::string t = g.text();
    if (utf8) MESSAGE("\n" << t);
    CHECK(g.rows() == 40);
    CHECK(g.cols() == 120);
    for (const char* title :
         {"column follow", "space-time", "observables since t=0.0 cyc (50 samples)", "PDF of v", "PDF of r"})
      CHECK(t.find(title) != std::string::npos);
    CHECK(g.lines()[0].find(utf8 ? "Γ=12.50" : "G=12.50") != std::string::npos);
    CHECK(g.lines()[39].find("statistics restarted") != std::string::npos);
    CHECK(g.lines()[39].find("? help") != std::string::npos);
    CHECK(g.lines()[39].find("30 fps") != std::string::npos);
    CHECK(g.lines()[39].find("key") == std::string::npos);  // no key pressed yet
    if (!utf8) CHECK(all_ascii(t));
  }
  ss.key_ms = 12.4;
  CHECK(compose_screen(f, 40, 120, ss, Style{true, true}).lines()[39].find("30 fps  key 12 ms") !=
        std::string::npos);
  ss.help = true;
  const std::string h = compose_screen(f, 40, 120, ss, Style{true, true}).text();
  CHECK(h.find("keys (any key closes)") != std::string::npos);
  CHECK(h.find("save a PNG / the data") != std::string::npos);
  const std::string small = compose_screen(f, 12, 50, ss, Style{false, false}).text();
  CHECK(small.find("terminal too small: need 64x20") != std::string::npos);
  // Every size in a range composes without trouble.
  for (int r = 0; r < 60; r += 3)
    for (int c = 0; c < 200; c += 7) {
      const Grid g = compose_screen(f, r, c, ss, Style{true, true});
      CHECK(g.rows() == r);
      CHECK(g.cols() == c);
    }
}

TEST_CASE("colour mode degrades: 256, 8, none (NO_COLOR, forced, too few colours)") {
  CHECK(detect_colour_mode(true, 256, nullptr, false) == ColourMode::C256);
  CHECK(detect_colour_mode(true, 8, nullptr, false) == ColourMode::C8);
  CHECK(detect_colour_mode(true, 2, nullptr, false) == ColourMode::None);
  CHECK(detect_colour_mode(false, 0, nullptr, false) == ColourMode::None);
  CHECK(detect_colour_mode(true, 256, "1", false) == ColourMode::None);
  CHECK(detect_colour_mode(true, 256, "", false) == ColourMode::C256);  // NO_COLOR set but empty: ignored
  CHECK(detect_colour_mode(true, 256, nullptr, true) == ColourMode::None);
}

TEST_CASE("box titles: a title too long for its box ends at a whole word") {
  const auto top_line = [](const std::string& title, int w) {
    Grid g(3, w);
    draw_box(g, 0, 0, 3, w, title, false);
    return g.lines()[0];
  };
  // Room for 10 cells (the box is 14 wide): "column follow" (13) becomes "column".
  CHECK(top_line("column follow", 14) == "+ column ----+");
  CHECK(top_line("column follow", 17) == "+ column follow +");  // fits: unchanged
  // Separators before the cut are dropped with the cut word: "space-time: heights" -> "space-time".
  CHECK(top_line("space-time: heights 0..12 d", 18).find(" space-time ") != std::string::npos);
  CHECK(top_line("space-time: heights 0..12 d", 18).find(':') == std::string::npos);
  // One word longer than the box is clipped (nothing else fits).
  CHECK(top_line("observables", 8) == "+ obse +");
}
