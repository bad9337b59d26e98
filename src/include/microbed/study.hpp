#pragma once
// `microbed figures` in the core: every run of the paper's figures 3-8, the Bizon comparison and the
// (Γ, g) map through one cache, then each figure's CSV, manifest and plots (docs/STUDY.md). The command
// line is app/'s (figures_cmd.cpp).
#include <optional>
#include <string>
#include <vector>

namespace microbed::study {
struct Plotters;  // map.hpp: how PNGs are drawn (empty: none)

struct FiguresOptions {
  std::string out;                             // output folder (created; resumes from its cache/)
  bool quick = false;                          // small statistics for CI
  bool quiet = false;                          // no progress on stderr
  int jobs = 0;                                // runs at once (0 = all cores); < 0 is a UsageError
  std::optional<std::vector<double>> gammas7;  // fig 7's Γ grid instead of the default
};
// Runs (or resumes) every figure into fo.out. Returns the exit status: 0 done, 1 a run or PNG failed,
// 130 interrupted (resumable). Bad options: cli::UsageError.
int run_figures(const FiguresOptions& fo, const Plotters& plotters);
}  // namespace microbed::study
