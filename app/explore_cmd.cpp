#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>

#include "microbed/app/cli.hpp"
#include "microbed/app/commands.hpp"
#include "microbed/compare.hpp"
#include "microbed/law_table.hpp"
#include "microbed/tui/app.hpp"

namespace microbed::tui {

int explore_main(int argc, char** argv) {
  return cli::guarded_main("explore", [&]() -> int {
    CLI::App app{"microbed explore: the live dashboard beside a running column (press ? inside for keys)"};
    app.name("microbed explore");
    cli::RunArgs args;
    cli::add_run_options(app, args);
    DashboardOptions o;
    app.add_option("--speed", o.speed, "simulated plate cycles per wall second; 0 = as fast as possible")
        ->check(CLI::Validator(
            [](std::string& text) -> std::string {
              try {
                size_t used = 0;
                const double v = std::stod(text, &used);
                if (used == text.size() && std::isfinite(v) && v >= 0) return {};
              } catch (const std::exception&) {
              }
              return "'" + text +
                     "' is not allowed: a number >= 0 (cycles per wall second; 0 = as fast as possible)";
            },
            "CYC/S"))
        ->capture_default_str();
    app.add_flag("--paused", o.paused, "start paused");
    app.add_option("--out", o.out_dir, "folder for saved snapshots (p: PNG) and data (w: JSON + CSV)")
        ->type_name("DIR")
        ->capture_default_str();
    app.add_flag("--ascii", o.ascii, "ASCII only (default: braille and Unicode on UTF-8 terminals)");
    app.add_flag("--no-colour,--no-color", o.no_colour, "monochrome (also when NO_COLOR is set)");
    std::string compare;
    app.add_option("--compare", compare,
                   "2-4 laws side by side, e.g. " + compare_example() + " (" + law_names(" ") + ", or " +
                       kRandomAuto + ": r drawn from the VDRC column's running PDF)")
        ->type_name("LAWS");
    app.add_option("--record-every", o.record_every, "plate cycles between recorded frames (R; default 0.1)")
        ->type_name("CYCLES");
    if (auto rc = cli::parse(app, argc, argv, "explore")) return *rc;  // one line, exit 2, like every command
    if (!(std::isfinite(o.record_every) && o.record_every > 0 && o.record_every <= 1e6))
      throw cli::UsageError("--record-every " + std::to_string(o.record_every) +
                            ": must be a number of plate cycles in (0, 1e6]");
    if (app.count("--compare") > 0 && compare.empty())
      throw cli::UsageError("--compare '': give 2 to 4 laws, e.g. " + compare_example());
    const Params p = cli::resolve(args);
    if (!compare.empty()) {
      try {
        o.compare = parse_compare(compare, !p.r_pdf_density.empty(), true, !p.r_table_v.empty());
      } catch (const std::invalid_argument& e) {
        throw cli::UsageError(e.what());
      }
    }
    // A folder given for saving must be usable now, not only when p/w is pressed. It is checked
    // without being left behind (save creates it when it first writes).
    if (app.count("--out") > 0) cli::usable_out_dir("--out", o.out_dir, /*keep=*/false);
    if (!isatty(STDIN_FILENO) || !isatty(STDOUT_FILENO)) {
      std::fputs(
          "microbed explore: needs a terminal (stdin and stdout must be a TTY); "
          "use 'microbed run' for a headless run\n",
          stderr);
      return 2;
    }
    return run_dashboard(p, o);
  });
}

}  // namespace microbed::tui
