cmake_minimum_required(VERSION 3.25)
project(microbed VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(MICROBED_SANITIZE "Build with ASan+UBSan" OFF)
option(MICROBED_FUZZ "Build libFuzzer targets (clang only)" OFF)
option(MICROBED_WITH_RENDER "Build the OSMesa renderer" ON)
option(MICROBED_WITH_TUI "Build the ncurses dashboard" ON)
option(MICROBED_WITH_PYTHON "Build the Python module microbed (python/, docs/PYTHON.md; needs pybind11-dev)" ON)
# The engine's test-only fault-injection hook (src/engine_fault.cpp) in the library and the binary, so
# `microbed run --validate` can be shown to fail on an injected fault (tests/e2e/core_validate_faults.sh).
# ON in the sanitize preset; OFF in release, whose event loop then has no trace of it.
option(MICROBED_FAULT_INJECTION "Compile the test-only fault-injection hook into the engine" OFF)
# Profile-guided optimisation of the event loop (src/engine.cpp only; docs/PERFORMANCE.md): GENERATE
# builds it instrumented, a training run writes profiles to MICROBED_PGO_DIR, USE rebuilds with them.
# scripts/build does all three for the release preset. Layout and branch decisions only: the same bits.
set(MICROBED_PGO "OFF" CACHE STRING "Profile-guided optimisation of the engine: OFF, GENERATE or USE")
set_property(CACHE MICROBED_PGO PROPERTY STRINGS OFF GENERATE USE)
set(MICROBED_PGO_DIR "${CMAKE_BINARY_DIR}/pgo" CACHE PATH "Where the engine's profiles are written and read")
if(NOT MICROBED_PGO MATCHES "^(OFF|GENERATE|USE)$")
  message(FATAL_ERROR "MICROBED_PGO=${MICROBED_PGO}: must be OFF, GENERATE or USE")
endif()
if(NOT MICROBED_PGO STREQUAL "OFF" AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  message(WARNING "MICROBED_PGO=${MICROBED_PGO} is for GCC; ignored for ${CMAKE_CXX_COMPILER_ID}")
  set(MICROBED_PGO "OFF")
endif()

if(MICROBED_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)
# A switch on an enum that misses one of its values (and has no default) does not build: a new law, contact
# model, scale or key action must be handled wherever the enum is switched on. The tree's enum switches list
# every case and have no default.
add_compile_options(-Werror=switch)
# sqrt without the errno check (inlined as one instruction); no result changes, errno is never read.
add_compile_options(-fno-math-errno)

find_package(PkgConfig REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(doctest REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)

# The data directory (presets, colour maps, shaders): found at run time relative to the
# executable, falling back to the source tree.
set(MICROBED_ASSETS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/assets")

add_subdirectory(src)
if(MICROBED_WITH_RENDER)
  add_subdirectory(render)
endif()
if(MICROBED_WITH_TUI)
  add_subdirectory(tui)
endif()
add_subdirectory(app)
# The Python module (python/): not under the sanitizers (python/CMakeLists.txt says why).
set(MICROBED_PYTHON_BUILT OFF)
if(MICROBED_SANITIZE)
  set(MICROBED_PYTHON_SKIP "the sanitize preset does not build the Python module (docs/PYTHON.md)")
elseif(MICROBED_WITH_PYTHON)
  add_subdirectory(python)
else()
  set(MICROBED_PYTHON_SKIP "configured with MICROBED_WITH_PYTHON=OFF")
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
