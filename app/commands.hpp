#pragma once
// The commands whose code lives in app/ (the executable): each parses its own options and returns the
// exit status. argv[0] is the command's name.
#include <cstdio>
#include <string>

#include "microbed/run.hpp"

namespace microbed {
int run_main(int argc, char** argv);    // `microbed run` (run_cmd.cpp)
int bench_main(int argc, char** argv);  // `microbed bench` (bench_cmd.cpp)
// Progress on stderr: a bar on a terminal, plain lines every 10 % otherwise.
Progress stderr_progress(const std::string& label);
void print_summary(std::FILE* out, const RunResult& r);
namespace study {
int sweep_main(int argc, char** argv);  // `microbed sweep` (sweep_cmd.cpp)
int merge_main(int argc, char** argv);  // `microbed merge` (sweep_cmd.cpp)
}  // namespace study
}  // namespace microbed
