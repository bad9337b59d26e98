# libFuzzer targets. Configure with clang and -DMICROBED_FUZZ=ON (see scripts/fuzz):
#   CC=clang CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DMICROBED_FUZZ=ON \
#     -DMICROBED_WITH_RENDER=OFF -DMICROBED_WITH_TUI=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
#   cmake --build build/fuzz --target microbed_fuzz_targets
# The core sources the readers need are compiled again into one instrumented library
# (-fsanitize=fuzzer-no-link,address,undefined), so the rest of the build is not instrumented.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "MICROBED_FUZZ needs clang (libFuzzer); the fuzz targets are not built")
  return()
endif()
set(fuzz_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
set(src ${PROJECT_SOURCE_DIR}/src)
add_library(microbed_fuzz_core STATIC ${src}/options.cpp ${PROJECT_SOURCE_DIR}/app/cli.cpp ${src}/params.cpp
  ${src}/laws.cpp ${src}/law_table.cpp ${src}/engine.cpp)
target_include_directories(microbed_fuzz_core PUBLIC ${src}/include ${PROJECT_SOURCE_DIR}/app/include)
target_compile_definitions(microbed_fuzz_core PUBLIC
  MICROBED_VERSION="${PROJECT_VERSION}" MICROBED_ASSETS_DIR="${MICROBED_ASSETS_DIR}")
target_compile_options(microbed_fuzz_core PRIVATE -fsanitize=fuzzer-no-link ${fuzz_flags})
target_link_libraries(microbed_fuzz_core PUBLIC CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt PkgConfig::TOMLPP)

add_custom_target(microbed_fuzz_targets)
foreach(t toml rpdf cli)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${fuzz_flags})
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${t} PRIVATE microbed_fuzz_core)
  set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(microbed_fuzz_targets fuzz_${t})
endforeach()
