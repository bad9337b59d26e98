# Benchmarks: built, never run as tests. `microbed bench` is the main entry; scripts here wrap it.
add_executable(microbed_bench_engine bench_engine.cpp)
target_link_libraries(microbed_bench_engine PRIVATE microbed::core)
if(MICROBED_WITH_TUI)
  add_executable(microbed_bench_tui_latency bench_tui_latency.cpp)
  target_link_libraries(microbed_bench_tui_latency PRIVATE microbed::core microbed::tui)
endif()
