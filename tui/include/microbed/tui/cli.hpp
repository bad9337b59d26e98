#pragma once
// Entry point of the dashboard (implemented in tui/).
namespace microbed::tui {
// `microbed explore [run options]`; argv[0] is "explore". Exits 2 without a terminal.
int explore_main(int argc, char** argv);
}  // namespace microbed::tui
