# Benchmarks: built, never run as tests. `microbed bench` is the main entry; scripts here wrap it.
add_executable(microbed_bench_engine bench_engine.cpp)
target_link_libraries(microbed_bench_engine PRIVATE microbed::core)
