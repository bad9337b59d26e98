#pragma once
// The terminal side of the dashboard.
#include <string>
#include <vector>

#include "microbed/compare.hpp"
#include "microbed/params.hpp"

namespace microbed::tui {

struct DashboardOptions {
  double speed = 5;  // simulated cycles per wall second; 0 = as fast as possible
  bool paused = false;
  std::string out_dir = ".";          // where p / w save files
  bool ascii = false;                 // force ASCII (no braille, box drawing or Greek)
  bool no_colour = false;             // force monochrome
  std::vector<CompareEntry> compare;  // 2-4 laws side by side (explore --compare); empty: one column
  double record_every = 0.1;          // cycles between recorded frames (R)
};

enum class ColourMode { None, C8, C256 };
// Monochrome when forced, when NO_COLOR is set and non-empty, or when the terminal has < 8 colours.
ColourMode detect_colour_mode(bool has_colours, int colours, const char* no_color_env, bool forced_off);

// Owns the terminal until q (returns 0) or SIGINT/SIGTERM/SIGHUP (returns 128 + signal); restores it
// on every way out, crash signals included.
int run_dashboard(const Params& p, const DashboardOptions& o);

}  // namespace microbed::tui
