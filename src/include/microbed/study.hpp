#pragma once
// Entry points of the study's commands (implemented in src/study/).
namespace microbed::study {
int sweep_main(int argc, char** argv);    // argv[0] is "sweep"
int merge_main(int argc, char** argv);    // argv[0] is "merge"
struct Plotters;                          // map.hpp: how PNGs are drawn (empty: none)
int figures_main(int argc, char** argv, const Plotters& plotters);  // argv[0] is "figures"
int map_main(int argc, char** argv, const Plotters& plotters);      // argv[0] is "map" (map.hpp)
}  // namespace microbed::study
