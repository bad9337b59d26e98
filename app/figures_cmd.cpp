// `microbed figures`: the command line of the core's run_figures (microbed/study.hpp).
#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "microbed/app/cli.hpp"
#include "microbed/app/commands.hpp"
#include "microbed/map.hpp"
#include "microbed/study.hpp"
#include "microbed/sweep.hpp"

namespace microbed::study {

namespace {
const char* kFiguresFooter = R"(
Full statistics: the paper's protocol (30000 collisions per rod warm-up, T = 5000 cycles, 10 samples per
cycle), seeds 1-4 per point, Γ = 1.5 2 3 5 7 10 15 20 30 50 (figs 5, 6), Γ = 2 ... 50 (fig 7; --fig7-gammas), CRC r grid
1 - r = log:0.01:0.08:16,0.005,0.002,0.001 (docs/STUDY.md). --quick: 500 cycles, 3000 collisions per rod, seeds 1-2,
Γ = 3 10 30 (figs 5, 6), Γ = 5 10 (fig 7), g/g0 = 1 and 1e-4.
Every run is cached by its parameters in DIR/cache: a rerun or an interrupted run recomputes only what is
missing. PNGs are written only when the executable has the renderer (see plots.json otherwise).)";

// --fig7-gammas: a list as in sweep, every Γ finite and > 0.
std::vector<double> parse_gammas7(const std::string& text) {
  std::vector<double> g7;
  try {
    g7 = parse_number_list(text);
  } catch (const std::exception& e) {
    throw cli::UsageError(fmt::format("--fig7-gammas {}: {}", text, e.what()));
  }
  for (double g : g7)
    if (!(g > 0) || !std::isfinite(g))
      throw cli::UsageError(
          fmt::format("--fig7-gammas {}: every Γ must be a finite number > 0 (got {})", text, g));
  if (g7.empty()) throw cli::UsageError(fmt::format("--fig7-gammas {}: needs at least one Γ", text));
  return g7;
}
}  // namespace

int figures_main(int argc, char** argv, const Plotters& plotters) {
  CLI::App app{"The data (and plots) of the paper's figures 3-8, the Bizon comparison, Z̄ and τ_D f versions.",
               "microbed figures"};
  FiguresOptions fo;
  app.add_option("--out", fo.out, "output folder (figure folders, plots.json, summary.json, cache/)")
      ->required()
      ->type_name("DIR")
      ->check(cli::non_empty("a folder name"));
  app.add_flag("--quick", fo.quick, "small statistics for CI (about a minute on 2 cores)");
  app.add_option("--jobs,-j", fo.jobs, "runs at once (default 0 = all cores)")
      ->type_name("INT")
      ->check(cli::non_empty("an integer >= 0 (0 = all cores)"));
  app.add_flag("--quiet,-q", fo.quiet, "no progress on stderr");
  std::string gammas7;
  auto* g7opt =
      app.add_option(
             "--fig7-gammas", gammas7,
             "fig 7's Γ grid instead of the default (a list as in sweep: 1.5,2,3 or log:2:50:9); e.g. to add "
             "Γ = 1.5, which sets the plot's axis by one guard-dominated point (docs/REPRODUCTION.md)")
          ->type_name("LIST");
  app.footer(kFiguresFooter);
  if (auto rc = cli::parse(app, argc, argv, "figures")) return *rc;
  return cli::guarded_main("figures", [&]() -> int {
    if (g7opt->count() > 0) fo.gammas7 = parse_gammas7(gammas7);
    return run_figures(fo, plotters);
  });
}

}  // namespace microbed::study
