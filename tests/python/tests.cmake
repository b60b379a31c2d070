# The Python package's tests (tests/python/, pytest with Debian's
# python3-pytest), included from tests/CMakeLists.txt. One CTest test per
# file, so that CTest runs them side by side; each imports the build tree's
# package (build/python) with the interpreter it was built for, runs the
# built CLI for comparison and draws with matplotlib's non-interactive Agg
# backend. Without the package (pybind11 or numpy missing) or without pytest
# the tests are still registered and fail, saying what to install: CI must
# not pass by skipping them.
if(NOT STICKSLIP_PYTHON)
  return()  # configured without the package (-DSTICKSLIP_PYTHON=OFF)
endif()
set(_python_tests_dir ${CMAKE_CURRENT_LIST_DIR})
set(_python_test_files test_api test_contracts test_equality test_errors test_example
                       test_interrupt test_leak test_schema test_threads)

if(STICKSLIP_HAVE_PYTHON)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest"
                  RESULT_VARIABLE _pytest_rc OUTPUT_QUIET ERROR_QUIET)
endif()
# What is missing, if anything: then each test only says so, and fails.
set(_python_test_missing "")
if(NOT STICKSLIP_HAVE_PYTHON)
  set(_python_test_missing "the Python package was not built: ${_python_missing} not found")
elseif(NOT _pytest_rc EQUAL 0)
  set(_python_test_missing "pytest is not installed for ${Python3_EXECUTABLE} (python3-pytest)")
endif()
foreach(_name IN LISTS _python_test_files)
  if(_python_test_missing)
    add_test(NAME python_${_name} COMMAND ${CMAKE_COMMAND} -E echo
             "MISSING: ${_python_test_missing} (scripts/setup.sh installs it)")
    set_tests_properties(python_${_name} PROPERTIES FAIL_REGULAR_EXPRESSION "MISSING"
                         LABELS python)
    continue()
  endif()
  add_test(NAME python_${_name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${_python_tests_dir}/${_name}.py
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_${_name} PROPERTIES LABELS python TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${STICKSLIP_PYTHON_PACKAGE_DIR};STICKSLIP_CLI=$<TARGET_FILE:stickslip>;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
endforeach()
