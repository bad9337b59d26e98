# microbed::core — the engine, the Session (run protocol), observers, analysis, the study (sweeps, map,
# figures) and the run-option table. No command-line library and no front-end header: app/ owns those.
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
find_package(ZLIB REQUIRED)  # .xyz.gz trajectories
add_library(microbed_core STATIC ${CORE_SOURCES})
add_library(microbed::core ALIAS microbed_core)
target_include_directories(microbed_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(microbed_core PUBLIC
  MICROBED_VERSION="${PROJECT_VERSION}"
  MICROBED_ASSETS_DIR="${MICROBED_ASSETS_DIR}")
if(MICROBED_FAULT_INJECTION)
  target_compile_definitions(microbed_core PUBLIC MICROBED_FAULT_INJECTION=1)
endif()
target_link_libraries(microbed_core
  PUBLIC nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE fmt::fmt PkgConfig::TOMLPP PkgConfig::FFTW Eigen3::Eigen ZLIB::ZLIB)

# Profile-guided optimisation of the event loop (see the top-level CMakeLists.txt).
if(MICROBED_PGO STREQUAL "GENERATE")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/engine.cpp PROPERTIES COMPILE_OPTIONS
    "-fprofile-generate;-fprofile-update=single;-fprofile-dir=${MICROBED_PGO_DIR}")
  target_link_options(microbed_core INTERFACE -fprofile-generate)
elseif(MICROBED_PGO STREQUAL "USE")
  # A profile older than an edit of engine.cpp is ignored for the functions that changed (no error);
  # scripts/build always trains afresh.
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/engine.cpp PROPERTIES COMPILE_OPTIONS
    "-fprofile-use;-fprofile-dir=${MICROBED_PGO_DIR};-fprofile-partial-training;-Wno-missing-profile;-Wno-coverage-mismatch")
endif()
