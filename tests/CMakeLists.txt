include(doctest)
# One test executable per area; each globs its own files so areas never edit each other's lists.
#   tests/core_*.cpp   -> microbed_core_tests
#   tests/study_*.cpp  -> microbed_study_tests
#   tests/render_*.cpp -> microbed_render_tests
#   tests/tui_*.cpp    -> microbed_tui_tests
#   tests/app_*.cpp    -> microbed_app_tests (the command layer: CLI11 options, map and Slurm commands)
# Shell-level end-to-end tests: tests/e2e/*.sh, each registered as a CTest test.
set(MICROBED_BIN $<TARGET_FILE:microbed>)
function(microbed_test_exe name pattern)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${pattern})
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/doctest_main.cpp ${srcs})
  target_link_libraries(${name} PRIVATE microbed::core doctest::doctest fmt::fmt ${ARGN})
  target_compile_definitions(${name} PRIVATE
    MICROBED_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}" MICROBED_EXE="$<TARGET_FILE:microbed>"
    $<$<BOOL:${MICROBED_SANITIZE}>:MICROBED_SANITIZED=1>)
  add_dependencies(${name} microbed)
  doctest_discover_tests(${name} PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
endfunction()
# The reference engine (tests/reference/, docs/TESTING.md): an independent implementation of docs/PHYSICS.md
# that the core tests compare the engine with, and the program that computes the reference table from it.
add_library(microbed_reference STATIC ${CMAKE_CURRENT_SOURCE_DIR}/reference/reference_engine.cpp)
target_include_directories(microbed_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/reference)
target_link_libraries(microbed_reference PUBLIC microbed::core)
add_executable(microbed_reference_table ${CMAKE_CURRENT_SOURCE_DIR}/reference/reference_table.cpp)
target_link_libraries(microbed_reference_table PRIVATE microbed_reference fmt::fmt)
microbed_test_exe(microbed_core_tests "core_*.cpp" microbed_reference)
microbed_test_exe(microbed_study_tests "study_*.cpp")
microbed_test_exe(microbed_app_tests "app_*.cpp" microbed::app)
if(MICROBED_WITH_RENDER)
  microbed_test_exe(microbed_render_tests "render_*.cpp" microbed::render)
  # The one writer of the reference images the render tests compare with (scripts/regen-render-refs); not a
  # test: the tests have no mode that writes a reference.
  add_executable(microbed_regen_render_refs regen_render_refs.cpp)
  target_link_libraries(microbed_regen_render_refs PRIVATE microbed::core microbed::render fmt::fmt)
  target_compile_definitions(microbed_regen_render_refs PRIVATE MICROBED_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()
if(MICROBED_WITH_TUI)
  microbed_test_exe(microbed_tui_tests "tui_*.cpp" microbed::tui)
endif()
# An e2e script exits 77 when it cannot run on this machine (ctest reports it as skipped, not passed).
# Scripts that test the deployment rather than the code run in the release suite only, not again under
# the sanitizers: slurm_array (a private Slurm cluster).
# The validating mode's own test: an engine compiled again with the fault-injection hook (in every build:
# the library under test is a copy, so the release library's event loop stays without the hook).
set(core_src ${PROJECT_SOURCE_DIR}/src)
add_library(microbed_fault_engine STATIC
  ${core_src}/engine.cpp ${core_src}/engine_fault.cpp ${core_src}/laws.cpp ${core_src}/law_table.cpp
  ${core_src}/params.cpp)
target_include_directories(microbed_fault_engine PUBLIC ${core_src}/include)
target_compile_definitions(microbed_fault_engine PUBLIC MICROBED_FAULT_INJECTION=1)
target_link_libraries(microbed_fault_engine PUBLIC fmt::fmt)
add_executable(microbed_fault_tests doctest_main.cpp fault_injection.cpp)
target_link_libraries(microbed_fault_tests PRIVATE microbed_fault_engine doctest::doctest)
doctest_discover_tests(microbed_fault_tests TEST_PREFIX "fault: " PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
# End-to-end scripts exit 77 for "skipped" (printing SKIP and the reason), which ctest reports as such.
file(GLOB e2e CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*.sh)
set(MICROBED_E2E_RELEASE_ONLY slurm_array)
foreach(s ${e2e})
  get_filename_component(n ${s} NAME_WE)
  if(MICROBED_SANITIZE AND n IN_LIST MICROBED_E2E_RELEASE_ONLY)
    continue()
  endif()
  add_test(NAME e2e.${n} COMMAND bash ${s} $<TARGET_FILE:microbed> ${CMAKE_SOURCE_DIR})
  set_tests_properties(e2e.${n} PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
  if(MICROBED_FAULT_INJECTION)
    set_tests_properties(e2e.${n} PROPERTIES ENVIRONMENT "MICROBED_FAULT_INJECTION=1")
  endif()
endforeach()
add_subdirectory(bench)
add_subdirectory(python)
if(MICROBED_FUZZ)
  add_subdirectory(fuzz)
endif()
if(MICROBED_SOAK)
  add_subdirectory(soak)
endif()
# The doctest main's own check (tests/doctest_main.cpp): a filter that names no test case fails, so a case
# CTest cannot name (a ';' in its name splits it) cannot pass without running.
add_test(NAME doctest.unmatched_filter_fails COMMAND microbed_core_tests --test-case=no-such-test-case)
set_tests_properties(doctest.unmatched_filter_fails PROPERTIES WILL_FAIL TRUE)
