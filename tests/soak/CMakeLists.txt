# The soak driver: not a test, not in CI. Build with -DMICROBED_SOAK=ON; run via scripts/soak.
add_executable(microbed_soak soak.cpp)
target_link_libraries(microbed_soak PRIVATE microbed::core Threads::Threads)
set_target_properties(microbed_soak PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
