#pragma once
// Every command of the executable (app/): each parses its own options and returns the exit status.
// argv[0] is the command's name. The work itself is the core's, the renderer's and the dashboard's.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "microbed/run.hpp"

namespace microbed {
int run_main(int argc, char** argv);    // `microbed run` (run_cmd.cpp)
int bench_main(int argc, char** argv);  // `microbed bench` (bench_cmd.cpp)
// Progress on stderr: a bar on a terminal, plain lines every 10 % otherwise.
Progress stderr_progress(const std::string& label);
void print_summary(std::FILE* out, const RunResult& r);

namespace study {
struct Plotters;                                                    // map.hpp
struct MapArgs;                                                     // map.hpp
int sweep_main(int argc, char** argv);                              // `microbed sweep` (sweep_cmd.cpp)
int merge_main(int argc, char** argv);                              // `microbed merge` (sweep_cmd.cpp)
int figures_main(int argc, char** argv, const Plotters& plotters);  // `microbed figures` (figures_cmd.cpp)
int map_main(int argc, char** argv, const Plotters& plotters);      // `microbed map` (map_cmd.cpp)
// `microbed merge` of map shard folders into one CSV table (the unsharded map.csv) (map_cmd.cpp).
int merge_map_main(const std::vector<std::string>& dirs, const std::string& out, bool allow_partial);
// Adds --gammas --g-scales --laws --ns --seeds --quick and every run option to `app` (map_cmd.cpp).
void add_map_options(CLI::App& app, MapArgs& a);
}  // namespace study

namespace render {
// `microbed render <frames|spacetime> ...`; argv[0] is "render" (render_cmd.cpp).
int cli_main(int argc, char** argv);
// The main job without a terminal: run the paper's default case, write a short frame sequence and a
// space-time plot to a folder, and say where. Returns the exit status (render_cmd.cpp).
int headless_main_job();
}  // namespace render

namespace tui {
// `microbed explore [run options]`; argv[0] is "explore". Exits 2 without a terminal (explore_cmd.cpp).
int explore_main(int argc, char** argv);
}  // namespace tui
}  // namespace microbed
