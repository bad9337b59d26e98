#include "microbed/tui/screen.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "microbed/tui/compare_screen.hpp"

namespace microbed::tui {

void track_heights(ScreenState& s, const Frame& f) {
  double top = f.snap.plate_z;
  for (double z : f.snap.z) top = std::max(top, z);
  if (f.stats_epoch != s.stats_epoch) {  // statistics restarted: forget the old heights
    s.stats_epoch = f.stats_epoch;
    s.max_top = top;
    s.follow_top = top;
  }
  s.max_top = std::max(s.max_top, top);
  s.follow_top = top >= s.follow_top ? top : 0.97 * s.follow_top + 0.03 * top;
}

void draw_message_line(Grid& g, const Frame& f, const ScreenState& s, const Style& st, int row, int cols,
                       const std::string& prefix) {
  char right[96];
  if (s.key_ms >= 0)
    std::snprintf(right, sizeof right, "  ? help  q quit  %3.0f fps  key %.0f ms ", s.fps, s.key_ms);
  else
    std::snprintf(right, sizeof right, "  ? help  q quit  %3.0f fps ", s.fps);
  const int rw = display_width(right);
  std::string msg = !f.error.empty() ? "ERROR: " + f.error : prefix + s.message;
  const bool err = !f.error.empty() || s.message_is_error;
  auto cells = utf8_cells(msg);
  const int room = cols - rw - 1;
  if (static_cast<int>(cells.size()) > room && room > 1) {
    msg.clear();
    for (int k = 0; k < room - 1; ++k) msg += cells[static_cast<size_t>(k)];
    msg += st.utf8 ? "…" : "~";
  }
  g.put(row, 1, msg, err ? Color::Red : Color::Yellow, err);
  g.put(row, cols - rw, right, Color::Cyan);
}

Grid compose_screen(const Frame& f, int rows, int cols, const ScreenState& s, const Style& st) {
  if (!f.cols.empty()) return compose_compare_screen(f, rows, cols, s, st);
  const Layout L = layout(rows, cols);
  if (L.too_small) return draw_too_small(L.rows, L.cols, L.need_rows, L.need_cols, st.utf8);
  Grid g(L.rows, L.cols);
  const Params& p = f.snap.params;

  // Status line, reverse video.
  {
    std::string t(1, ' ');
    t.append(status_text(f, st.utf8, L.cols - 1));
    g.put(0, 0, t, Color::Default, true);
    for (int c = 0; c < L.cols; ++c) g.at(0, c).reverse = true;
  }

  // Column.
  {
    const Rect& r = L.column;
    const double top = s.scale == HeightScale::Follow ? s.follow_top : s.max_top;
    const HeightMap hm = height_map(p, s.scale, top);
    // "column follow", or the scale's name alone where the box is too narrow for both words.
    const std::string title = std::string("column ") + height_scale_name(s.scale);
    draw_box(g, r.y, r.x, r.h, r.w, display_width(title) <= r.w - 4 ? title : height_scale_name(s.scale),
             st.utf8);
    g.blit(r.y + 1, r.x + 1, draw_column(f.snap, hm, r.h - 2, r.w - 2, st));
    char buf[48];
    std::snprintf(buf, sizeof buf, "rest %d", f.snap.n_resting);
    g.put(r.bottom() - 1, r.x + 2, buf);
  }

  // Space-time strip: height range from the samples on screen.
  {
    const Rect& r = L.spacetime;
    const int px = (r.w - 2) * (st.utf8 ? 2 : 1);
    double top = f.snap.plate_z;
    const size_t n = f.trace.size(), k0 = n > static_cast<size_t>(px) ? n - static_cast<size_t>(px) : 0;
    for (size_t k = k0; k < n; ++k)
      for (double z : f.trace[k].z) top = std::max(top, z);
    const HeightMap hm =
        height_map(p, s.scale == HeightScale::Log ? HeightScale::Log : HeightScale::Fixed, top);
    char title[96];
    const double span = n > k0 ? f.trace.back().t_cycles - f.trace[k0].t_cycles : 0.0;
    std::snprintf(title, sizeof title, "space-time: heights 0..%.0f d, last %.1f cycles", hm.hi / kD, span);
    draw_box(g, r.y, r.x, r.h, r.w, title, st.utf8);
    g.blit(r.y + 1, r.x + 1, draw_spacetime(f.trace, hm, r.h - 2, r.w - 2, st));
    // Its time axis on the bottom border: the oldest and the newest sample shown, in plate cycles.
    if (n > k0) {
      char t0[32], t1[32];
      std::snprintf(t0, sizeof t0, " t=%.1f ", f.trace[k0].t_cycles);
      std::snprintf(t1, sizeof t1, " t=%.1f cyc ", f.trace.back().t_cycles);
      const int w1 = display_width(t1);
      if (r.w >= display_width(t0) + w1 + 6) {
        g.put(r.bottom() - 1, r.x + 2, t0);
        g.put(r.bottom() - 1, r.x + r.w - 2 - w1, t1);
      }
    }
  }

  // Observables.
  {
    const Rect& r = L.observables;
    char title[96];
    std::snprintf(title, sizeof title, "observables since t=%.1f cyc (%llu samples)", f.stats_since_cycles,
                  static_cast<unsigned long long>(f.snap.samples));
    draw_box(g, r.y, r.x, r.h, r.w, title, st.utf8);
    g.blit(r.y + 1, r.x + 1, draw_observables(f.series, r.h - 2, r.w - 2, st));
  }

  // Histograms.
  {
    const Rect& r = L.hist_v;
    draw_box(g, r.y, r.x, r.h, r.w, "PDF of v (m/s)", st.utf8);
    double vlo = 0, vhi = 0;
    v_view_range(f.snap.v_hist, vlo, vhi);
    g.blit(r.y + 1, r.x + 1, draw_histogram(f.snap.v_hist, r.h - 2, r.w - 2, st, 0.0, vlo, vhi, ""));
  }
  {
    const Rect& r = L.hist_r;
    double lo = 0, hi = 1;
    r_view_range(f.snap.r_hist, lo, hi);
    lo = std::min(lo, std::floor(p.r_c / 0.05) * 0.05);
    char title[64];
    std::snprintf(title, sizeof title, "PDF of r, mark at r_c = %.2f (CRC's)", p.r_c);
    draw_box(g, r.y, r.x, r.h, r.w, title, st.utf8);
    g.blit(r.y + 1, r.x + 1, draw_histogram(f.snap.r_hist, r.h - 2, r.w - 2, st, p.r_c, lo, hi, ""));
  }

  draw_message_line(g, f, s, st, L.rows - 1, L.cols, "");
  if (s.help) g.blit(L.help.y, L.help.x, draw_help(L.help.h, L.help.w, st));
  return g;
}

KeyResult map_key(int ch) {
  KeyResult k;
  auto cmd = [&](Cmd c, double v = 0) {
    k.action = UiAction::Command;
    k.cmd = Command{c, v};
  };
  switch (ch) {
    case 'q':
    case 'Q':
      k.action = UiAction::Quit;
      break;
    case '?':
    case 'h':
      k.action = UiAction::Help;
      break;
    case 'v':
      k.action = UiAction::CycleScale;
      break;
    case 'p':
      k.action = UiAction::SavePng;
      break;
    case 'w':
      k.action = UiAction::SaveData;
      break;
    case 'R':
      cmd(Cmd::Record);
      break;
    case '\t':
      cmd(Cmd::Select, 1);
      break;
    case kKeyBtab:
      cmd(Cmd::Select, -1);
      break;
    case ' ':
      cmd(Cmd::TogglePause);
      break;
    case '.':
      cmd(Cmd::StepEvent);
      break;
    case 'c':
      cmd(Cmd::StepCycle);
      break;
    case '+':
    case '=':
    case kKeyUp:
      cmd(Cmd::Gamma, 0.1);
      break;
    case '-':
    case '_':
    case kKeyDown:
      cmd(Cmd::Gamma, -0.1);
      break;
    case ']':
    case kKeyPgUp:
      cmd(Cmd::Gamma, 1.0);
      break;
    case '[':
    case kKeyPgDn:
      cmd(Cmd::Gamma, -1.0);
      break;
    case 'g':
      cmd(Cmd::GScale, 1);
      break;
    case 'G':
      cmd(Cmd::GScale, -1);
      break;
    case 'l':
      cmd(Cmd::Law, 1);
      break;
    case 'L':
      cmd(Cmd::Law, -1);
      break;
    case 'N':
      cmd(Cmd::N, 1);
      break;
    case 'n':
      cmd(Cmd::N, -1);
      break;
    case 'E':
      cmd(Cmd::Restitution, 0.01);
      break;
    case 'e':
      cmd(Cmd::Restitution, -0.01);
      break;
    case 'T':
      cmd(Cmd::Tc, 10.0);
      break;
    case 't':
      cmd(Cmd::Tc, 0.1);
      break;
    case 'S':
      cmd(Cmd::Speed, 1);
      break;
    case 's':
      cmd(Cmd::Speed, -1);
      break;
    case 'f':
      cmd(Cmd::FlatOut);
      break;
    case 'r':
      cmd(Cmd::ResetStats);
      break;
    case 'x':
      cmd(Cmd::NewSeed);
      break;
    default:
      break;
  }
  return k;
}

}  // namespace microbed::tui
