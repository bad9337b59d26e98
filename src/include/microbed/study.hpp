#pragma once
// Entry points of the study's commands still implemented in the core (src/study/; sweep and merge are in
// app/commands.hpp).
namespace microbed::study {
struct Plotters;                          // map.hpp: how PNGs are drawn (empty: none)
int figures_main(int argc, char** argv, const Plotters& plotters);  // argv[0] is "figures"
int map_main(int argc, char** argv, const Plotters& plotters);      // argv[0] is "map" (map.hpp)
}  // namespace microbed::study
