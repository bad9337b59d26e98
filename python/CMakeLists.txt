# The Python module `microbed` (docs/PYTHON.md): the package python/microbed/ and its extension _core
# (pybind11, Debian's pybind11-dev, for Debian's /usr/bin/python3), laid out in build/<preset>/python/ so
# that `PYTHONPATH=build/release/python /usr/bin/python3 -c "import microbed"` works, and installed by
# `cmake --install` into <prefix>/lib/python3/dist-packages/microbed (on /usr/bin/python3's path for
# /usr/local).
#
# Not in the sanitize preset: an ASan-instrumented extension cannot be loaded into an uninstrumented
# python without LD_PRELOADing the sanitizer runtime, which then reports python's own allocations. That
# preset registers python.module as a skipped test saying so (tests/python/CMakeLists.txt).
set(MICROBED_PYTHON "/usr/bin/python3" CACHE FILEPATH "The Python interpreter the module is built for")
set(PYBIND11_PYTHON_VERSION 3 CACHE STRING "")
set(PYTHON_EXECUTABLE ${MICROBED_PYTHON} CACHE FILEPATH "" FORCE)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "microbed: pybind11 not found (Debian: pybind11-dev): the Python module is not built")
  set(MICROBED_PYTHON_BUILT OFF PARENT_SCOPE)
  set(MICROBED_PYTHON_SKIP "pybind11 not found (scripts/setup installs pybind11-dev)" PARENT_SCOPE)
  return()
endif()

# The core goes into a shared object: position-independent code, with calls inside the library bound at
# compile time (-fno-semantic-interposition) so its code is what the executable gets (the same bits, the
# same speed; docs/PERFORMANCE.md, "Python").
set_property(TARGET microbed_core PROPERTY POSITION_INDEPENDENT_CODE ON)
set_property(TARGET microbed_core APPEND PROPERTY COMPILE_OPTIONS -fno-semantic-interposition)

set(MICROBED_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
pybind11_add_module(microbed_python MODULE module.cpp)
set_target_properties(microbed_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${MICROBED_PYTHON_DIR}/microbed)
target_link_libraries(microbed_python PRIVATE microbed::core)

# The pure-Python part, copied next to the extension at build time.
file(GLOB MICROBED_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/microbed/*.py)
set(py_outputs)
foreach(f ${MICROBED_PY_SOURCES})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${MICROBED_PYTHON_DIR}/microbed/${n}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${MICROBED_PYTHON_DIR}/microbed/${n}
    DEPENDS ${f})
  list(APPEND py_outputs ${MICROBED_PYTHON_DIR}/microbed/${n})
endforeach()
add_custom_target(microbed_python_files ALL DEPENDS ${py_outputs})
add_dependencies(microbed_python microbed_python_files)

install(TARGETS microbed_python LIBRARY DESTINATION lib/python3/dist-packages/microbed)
install(FILES ${MICROBED_PY_SOURCES} DESTINATION lib/python3/dist-packages/microbed)
set(MICROBED_PYTHON_BUILT ON PARENT_SCOPE)
