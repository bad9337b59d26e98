// microbed: the executable. Dispatches to the commands (each parses its own options) and hands the study
// commands their plotters (the renderer, when built).
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string_view>

#include "microbed/app/cli.hpp"
#include "microbed/app/commands.hpp"
#include "microbed/map.hpp"
#include "microbed/study.hpp"
#include "microbed/suggest.hpp"
#ifdef MICROBED_HAVE_RENDER
#include "microbed/app/commands.hpp"
#include "microbed/app/plotters.hpp"
#endif
#ifdef MICROBED_HAVE_TUI
#include "microbed/app/commands.hpp"
#endif

namespace {
const char* kUsage =
    "microbed " MICROBED_VERSION
    " — event-driven granular column under (micro)gravity\n"
    "\n"
    "usage: microbed [COMMAND] [OPTIONS]\n"
    "\n"
    "With no command: the dashboard on a terminal, otherwise a headless export of the paper's default case.\n"
    "\n"
    "commands:\n"
    "  run       one parameter point, the paper's protocol (summary, --json, --out DIR)\n"
    "  sweep     a grid of points in parallel, resumable (--out DIR), shardable (--shard K/M)\n"
    "  merge     combine shard outputs of a sweep into one table\n"
    "  figures   the data (and plots) of the paper's figures 3-8 (--quick for CI)\n"
    "  map       the (Γ, g) phase map: λ, Z̄, τ_D f, regime; heat maps (resumable, shardable)\n"
    "  render    headless OSMesa frames, frame sequences and space-time plots (PNG)\n"
    "  explore   the live ncurses dashboard beside a running column\n"
    "  bench     collisions per second of the engine (--json)\n"
    "\n"
    "  microbed COMMAND --help   options of a command, with units and defaults\n"
    "  microbed --version\n";
}  // namespace

int main(int argc, char** argv) {
  using namespace microbed;
#ifdef MICROBED_HAVE_RENDER
  const study::Plotters plotters =
      study::render_plotters();  // `figures` and `map` draw PNGs through the renderer
#else
  const study::Plotters plotters;  // no renderer: the plot descriptions and CSVs only
#endif
  if (argc >= 2) {
    const std::string_view cmd = argv[1];
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (cmd == "--version" || cmd == "-V") {
      std::printf("microbed %s\n", MICROBED_VERSION);
      return 0;
    }
    if (cmd == "run") return run_main(argc - 1, argv + 1);
    if (cmd == "bench") return bench_main(argc - 1, argv + 1);
    if (cmd == "sweep") return study::sweep_main(argc - 1, argv + 1);
    if (cmd == "merge") return study::merge_main(argc - 1, argv + 1);
    if (cmd == "figures") return study::figures_main(argc - 1, argv + 1, plotters);
    if (cmd == "map") return study::map_main(argc - 1, argv + 1, plotters);
#ifdef MICROBED_HAVE_RENDER
    if (cmd == "render") return render::cli_main(argc - 1, argv + 1);
#endif
#ifdef MICROBED_HAVE_TUI
    if (cmd == "explore") return tui::explore_main(argc - 1, argv + 1);
#endif
    const std::string near = microbed::did_you_mean(cmd, {"run", "sweep", "merge", "figures", "map", "render",
                                                          "explore", "bench", "help", "--help", "--version"});
    std::fprintf(
        stderr,
        "microbed: unknown command '%s'%s; allowed: run, sweep, merge, figures, map, render, explore, "
        "bench (see microbed --help)\n",
        argv[1], near.c_str());
    return 2;
  }
  // The main job.
#ifdef MICROBED_HAVE_TUI
  if (isatty(STDOUT_FILENO) && isatty(STDIN_FILENO)) {
    char arg0[] = "explore";
    char* av[] = {arg0, nullptr};
    return tui::explore_main(1, av);
  }
#endif
#ifdef MICROBED_HAVE_RENDER
  return render::headless_main_job();
#else
  char arg0[] = "run";
  char* av[] = {arg0, nullptr};
  return run_main(1, av);
#endif
}
