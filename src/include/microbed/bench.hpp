#pragma once
namespace microbed {
int bench_main(int argc, char** argv);  // `microbed bench`; argv[0] is "bench"
int run_main(int argc, char** argv);    // `microbed run`; argv[0] is "run"
}  // namespace microbed
