# microbed::core — the engine, run protocol, observers, analysis, study and shared CLI helpers.
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER CORE_SOURCES EXCLUDE REGEX "/cli/main\\.cpp$")
add_library(microbed_core STATIC ${CORE_SOURCES})
add_library(microbed::core ALIAS microbed_core)
target_include_directories(microbed_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(microbed_core PUBLIC
  MICROBED_VERSION="${PROJECT_VERSION}"
  MICROBED_ASSETS_DIR="${MICROBED_ASSETS_DIR}")
target_link_libraries(microbed_core
  PUBLIC nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads
  PRIVATE fmt::fmt PkgConfig::TOMLPP PkgConfig::FFTW Eigen3::Eigen)
