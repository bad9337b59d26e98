#pragma once
// The whole screen as a pure function of (frame, size, UI state): the ncurses loop only blits the
// result. Also the key map, so both are testable without a terminal.
#include <optional>
#include <string>

#include "microbed/tui/frame.hpp"
#include "microbed/tui/grid.hpp"
#include "microbed/tui/layout.hpp"
#include "microbed/tui/sim.hpp"
#include "microbed/tui/widgets.hpp"

namespace microbed::tui {

struct ScreenState {
  bool help = false;
  HeightScale scale = HeightScale::Follow;
  double follow_top = 0;              // m, smoothed column top (rises at once, decays slowly)
  double max_top = 0;                 // m, highest top since the statistics reset
  std::uint64_t stats_epoch = ~0ULL;  // to notice a statistics reset
  std::string message;                // shown on the message line
  bool message_is_error = false;
  double fps = 0;      // measured UI frames per second
  double key_ms = -1;  // last key -> command applied -> drawn, ms (< 0: none yet)
};

// Update follow_top / max_top from a new frame.
void track_heights(ScreenState& s, const Frame& f);
Grid compose_screen(const Frame& f, int rows, int cols, const ScreenState& s, const Style& st);
// The message line at `row`: the last message (after `prefix`) or the engine's error, and on the right the
// key hints, the UI's frame rate and the last key's latency.
void draw_message_line(Grid& g, const Frame& f, const ScreenState& s, const Style& st, int row, int cols,
                       const std::string& prefix);

// UI-local actions (everything else goes to the simulator as a Command).
enum class UiAction { None, Quit, Help, CycleScale, SavePng, SaveData, Command };
struct KeyResult {
  UiAction action = UiAction::None;
  Command cmd{Cmd::Quit, 0};
};
// `ch` is an ncurses key code (KEY_UP etc. given by the caller's constants below, or a character).
inline constexpr int kKeyUp = 0403, kKeyDown = 0402, kKeyPgUp = 0523, kKeyPgDn = 0522, kKeyBtab = 0541;
KeyResult map_key(int ch);

}  // namespace microbed::tui
