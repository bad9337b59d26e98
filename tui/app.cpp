// The loop that owns the terminal: ncurses setup and teardown, signal handling, input, and blitting
// the composed screen. Everything drawn comes from compose_screen (screen.cpp), a pure function.
#include "microbed/tui/app.hpp"

#include <curses.h>
#include <langinfo.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <clocale>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <future>
#include <string>

#include "microbed/options.hpp"
#include "microbed/stop_signals.hpp"
#include "microbed/tui/record.hpp"
#include "microbed/tui/save.hpp"
#include "microbed/tui/screen.hpp"
#include "microbed/tui/sim.hpp"
#ifdef MICROBED_TUI_HAVE_RENDER
#include "microbed/render/render.hpp"
#endif

namespace microbed::tui {

namespace {

std::atomic<bool> g_curses_active{false};

void on_crash_signal(int sig) {
  // Restore the terminal first (endwin is not async-signal-safe, but the process is going down and
  // a wrecked terminal is worse), then die of the same signal so the exit status tells the truth.
  if (g_curses_active.exchange(false)) {
    endwin();
    const char msg[] = "microbed explore: crashed on a signal; terminal restored\n";
    (void)!write(STDERR_FILENO, msg, sizeof msg - 1);
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// A crash restores the terminal; SIGINT, SIGTERM and SIGHUP end the loop (StopSignals in run_dashboard).
void install_crash_signals() {
  struct sigaction sc {};
  sc.sa_handler = on_crash_signal;
  sigemptyset(&sc.sa_mask);
  sc.sa_flags = SA_RESETHAND;
  for (int s : {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL}) sigaction(s, &sc, nullptr);
}

// The terminal session: endwin() on every way out of the scope.
struct Curses {
  SCREEN* screen = nullptr;
  Curses() {
    // newterm, not initscr: an unknown TERM is an error we report, not an exit inside ncurses.
    screen = newterm(nullptr, stdout, stdin);
    if (!screen) {
      const char* term = std::getenv("TERM");
      throw cli::UsageError(std::string("cannot drive this terminal (TERM=") + (term ? term : "unset") +
                            "); try TERM=xterm-256color");
    }
    set_term(screen);
    g_curses_active = true;
    cbreak();
    noecho();
    nonl();
    keypad(stdscr, TRUE);
    curs_set(0);
    timeout(10);  // getch() tick: 10 ms
  }
  ~Curses() {
    if (g_curses_active.exchange(false)) endwin();
    if (screen) delscreen(screen);
  }
  Curses(const Curses&) = delete;
  Curses& operator=(const Curses&) = delete;
};

// w: the frame's data (single mode: one JSON + CSV pair; compare mode: one pair per law).
void save_data(const Frame& f, const std::string& dir, const std::string& stem, ScreenState& ss) {
  try {
    if (f.cols.empty()) {
      ss.message = "saved " + save_frame(f, dir, stem) + " (+ .csv, .xyz)";
    } else {
      std::string names;
      for (const ColumnFrame& c : f.cols) {
        if (c.waiting) continue;
        Frame one = f;
        one.cols.clear();
        one.snap = c.snap;
        one.series = c.series;
        one.trace = c.trace;
        std::string law = c.label;
        std::replace(law.begin(), law.end(), ':', '-');
        save_frame(one, dir, stem + "-" + law);
        names += (names.empty() ? "" : ", ") + law;
      }
      ss.message = "saved " + dir + "/" + stem + "-{" + names + "}.json (+ .csv, .xyz)";
    }
    ss.message_is_error = false;
  } catch (const std::exception& ex) {
    ss.message = std::string("save failed: ") + ex.what();
    ss.message_is_error = true;
  }
}

#ifdef MICROBED_TUI_HAVE_RENDER
// p: the column (compare mode: every law side by side) as a PNG, drawn on its own thread.
std::future<std::string> start_png(const Frame& f, const std::string& path) {
  std::vector<Snapshot> snaps;
  std::vector<std::string> labels;
  for (const ColumnFrame& c : f.cols)
    if (!c.waiting) {
      snaps.push_back(c.snap);
      labels.push_back(c.label);
    }
  return std::async(std::launch::async, [snap = f.snap, snaps, labels, path] {
    if (snaps.empty()) {
      render::write_column_png(snap, path);
    } else {
      render::FrameOptions fo;
      fo.width = 960 * static_cast<int>(snaps.size());
      render::write_compare_png(snaps, labels, path, fo);
    }
    return path;
  });
}
#endif

// Colour pairs 1..7 when the terminal has colours and they are not switched off (NO_COLOR, --no-colour).
ColourMode start_colours(bool forced_off) {
  const char* no_color = std::getenv("NO_COLOR");
  if (forced_off || (no_color && *no_color) || !has_colors()) return ColourMode::None;
  start_color();
  // The terminal's own background where it allows that, black otherwise.
  const short bg = use_default_colors() == OK ? -1 : COLOR_BLACK;
  const ColourMode mode = detect_colour_mode(true, COLORS, no_color, forced_off);
  const short cols[] = {COLOR_RED,     COLOR_GREEN, COLOR_YELLOW, COLOR_BLUE,
                        COLOR_MAGENTA, COLOR_CYAN,  COLOR_WHITE};
  if (mode != ColourMode::None)
    for (int k = 0; k < 7; ++k) init_pair(static_cast<short>(k + 1), cols[k], bg);
  return mode;
}

// The composed screen onto the terminal.
void blit(const Grid& g, const Style& st) {
  for (int y = 0; y < g.rows(); ++y)
    for (int x = 0; x < g.cols(); ++x) {
      const Cell& c = g.at(y, x);
      attr_t a = A_NORMAL;
      if (st.colour && c.fg != Color::Default)
        a |= COLOR_PAIR(static_cast<int>(c.fg));  // pairs 1..7 = Red..White
      if (c.bold) a |= A_BOLD;
      if (c.reverse) a |= A_REVERSE;
      attrset(a);
      mvaddstr(y, x, c.ch.c_str());
    }
  attrset(A_NORMAL);
  refresh();
}

}  // namespace

ColourMode detect_colour_mode(bool has_colours, int colours, const char* no_color_env, bool forced_off) {
  if (forced_off || (no_color_env && *no_color_env) || !has_colours || colours < 8) return ColourMode::None;
  return colours >= 256 ? ColourMode::C256 : ColourMode::C8;
}

namespace {

using Clock = std::chrono::steady_clock;

// The terminal loop's state between ticks: what is on screen, the key being timed, the PNG being written.
struct DashboardLoop {
  Simulator& sim;
  const DashboardOptions& o;
  const Style& st;
  ScreenState ss;
  std::uint64_t seen_msg = 0;
  Clock::time_point last_draw = Clock::now() - std::chrono::seconds(1), fps_t0 = Clock::now();
  int fps_frames = 0, save_k = 0;
#ifdef MICROBED_TUI_HAVE_RENDER
  std::future<std::string> png_job;
#endif
  bool key_pending = false;
  std::uint64_t key_msg_before = 0;
  Clock::time_point key_t0 = Clock::now();

  // `p`: a PNG of the frame, written on its own thread (one at a time).
  void save_png(const std::shared_ptr<const Frame>& f) {
#ifdef MICROBED_TUI_HAVE_RENDER
    if (png_job.valid()) {
      ss.message = "still writing the previous PNG";
    } else {
      const std::string path = o.out_dir + "/" + save_stem(++save_k) + ".png";
      png_job = start_png(*f, path);
      ss.message = "writing " + path + " ...";
    }
#else
    (void)f;
    ss.message = "PNG snapshots need the renderer (this build has none)";
#endif
    ss.message_is_error = false;
  }

  // One key; true when it quits.
  bool key(int ch, const std::shared_ptr<const Frame>& f) {
    if (ch == KEY_RESIZE) return false;  // ncurses has updated LINES/COLS; the next draw lays out again
    if (ss.help) {
      ss.help = false;  // any key closes the overlay (q too, without quitting)
      return ch == 'q' || ch == 'Q';
    }
    const KeyResult k = map_key(ch);
    switch (k.action) {
      case UiAction::Quit:
        return true;
      case UiAction::Help:
        ss.help = true;
        break;
      case UiAction::CycleScale:
        ss.scale = ss.scale == HeightScale::Follow  ? HeightScale::Fixed
                   : ss.scale == HeightScale::Fixed ? HeightScale::Log
                                                    : HeightScale::Follow;
        ss.message = std::string("column height scale: ") + height_scale_name(ss.scale);
        ss.message_is_error = false;
        break;
      case UiAction::SaveData:
        save_data(*f, o.out_dir, save_stem(++save_k), ss);
        break;
      case UiAction::SavePng:
        save_png(f);
        break;
      case UiAction::Command:
        // Key latency: from here until a frame carrying the command's message is drawn.
        key_t0 = Clock::now();
        key_msg_before = f->message_id;
        key_pending = true;
        sim.post(k.cmd);
        break;
      case UiAction::None:
        break;
    }
    return false;
  }

  // True when a PNG job finished (its message then shows at once).
  bool png_done() {
#ifdef MICROBED_TUI_HAVE_RENDER
    if (!png_job.valid() || png_job.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
      return false;
    try {
      ss.message = "saved " + png_job.get();
      ss.message_is_error = false;
    } catch (const std::exception& ex) {
      ss.message = std::string("PNG failed: ") + ex.what();
      ss.message_is_error = true;
    }
    return true;
#else
    return false;
#endif
  }

  // Draws the newest frame, timing a pending key and counting frames per second.
  void draw(Clock::time_point now) {
    const auto f = sim.frame();
    if (f->message_id != seen_msg) {
      seen_msg = f->message_id;
      ss.message = f->message;
      ss.message_is_error = false;
    }
    const bool key_done = key_pending && f->message_id != key_msg_before;
    track_heights(ss, *f);
    int rows = 0, cols = 0;
    getmaxyx(stdscr, rows, cols);
    const Grid g = compose_screen(*f, rows, cols, ss, st);
    blit(g, st);
    if (key_done) {
      ss.key_ms = std::chrono::duration<double, std::milli>(Clock::now() - key_t0).count();
      key_pending = false;
    }
    last_draw = now;
    ++fps_frames;
    const double el = std::chrono::duration<double>(now - fps_t0).count();
    if (el >= 1.0) {
      ss.fps = fps_frames / el;
      fps_frames = 0;
      fps_t0 = now;
    }
  }

  // Until a key quits or a signal comes; the exit status.
  int run() {
    const auto frame_dt = std::chrono::milliseconds(25);  // checked every ~10 ms tick: ~30 fps
    for (;;) {
      const int ch = getch();
      if (const int sig = StopSignals::caught()) return 128 + sig;
      bool force = false;
      if (ch != ERR) {
        force = true;
        if (key(ch, sim.frame())) return 0;
      }
      if (png_done()) force = true;
      const auto now = Clock::now();
      if (key_pending && sim.frame()->message_id != key_msg_before) force = true;  // show a change at once
      if (!force && now - last_draw < frame_dt) continue;
      draw(now);
    }
  }
};

}  // namespace

int run_dashboard(const Params& p, const DashboardOptions& o) {
  std::setlocale(LC_ALL, "");
  Style st;
  st.utf8 = !o.ascii && std::strcmp(nl_langinfo(CODESET), "UTF-8") == 0;

  SimOptions so;
  so.speed = o.speed;
  so.paused = o.paused;
  so.compare = o.compare;
  so.record_every = o.record_every;
  so.sink = make_png_sink(o.out_dir);  // null without the renderer: R then says so
  Simulator sim(p, so);                // throws on bad parameters, before the terminal is touched

  install_crash_signals();
  StopSignals::clear();
  const StopSignals stop_signals({SIGINT, SIGTERM, SIGHUP});
  int rc = 0;
  {
    Curses curses;
    st.colour = start_colours(o.no_colour) != ColourMode::None;
    sim.start();
    DashboardLoop loop{sim, o, st};
    rc = loop.run();
    sim.stop();
  }  // endwin
  return rc;
}

}  // namespace microbed::tui
