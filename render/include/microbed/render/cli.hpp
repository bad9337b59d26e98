#pragma once
// Entry points of the renderer's commands (implemented in render/).
namespace microbed::render {
// `microbed render <frames|spacetime> ...`; argv[0] is "render".
int cli_main(int argc, char** argv);
// The main job without a terminal: run the paper's default case, write a short frame sequence and a
// space-time plot to a folder, and say where. Returns the exit status.
int headless_main_job();
}  // namespace microbed::render
