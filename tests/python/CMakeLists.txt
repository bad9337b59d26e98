# The Python tests (pytest under /usr/bin/python3; docs/PYTHON.md, docs/TESTING.md): one ctest entry per
# file, each against this build's module (build/<preset>/python) and executable. Where the module is not
# built (the sanitize preset), python.module is a skipped test saying why.
if(NOT MICROBED_PYTHON_BUILT)
  add_test(NAME python.module COMMAND sh -c "echo 'SKIP: ${MICROBED_PYTHON_SKIP}'; exit 77")
  set_tests_properties(python.module PROPERTIES SKIP_RETURN_CODE 77)
  return()
endif()
file(GLOB py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(t ${py_tests})
  get_filename_component(n ${t} NAME_WE)
  string(REGEX REPLACE "^test_" "" n ${n})
  add_test(NAME python.${n}
    COMMAND ${MICROBED_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py ${t}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${n} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MICROBED_EXE=$<TARGET_FILE:microbed>;MICROBED_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
