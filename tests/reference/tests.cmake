# Checks of the independent reference simulator (tests/reference/, Python 3
# with numpy and scipy from Debian) and the corpus of lab recordings made with
# it. Included from tests/CMakeLists.txt before the other suites, so that they
# can use the corpus:
#
#   STICKSLIP_REFERENCE_CORPUS_DIR   where the fixture writes the corpus
#                                    (manifest.json and one CSV per recording)
#   fixture "reference_corpus"       add FIXTURES_REQUIRED reference_corpus to a
#                                    test that reads it (for GoogleTest:
#                                    gtest_discover_tests(... PROPERTIES
#                                    FIXTURES_REQUIRED reference_corpus))
#
# The interpreter must import numpy and scipy: the first of /usr/bin/python3
# (where Debian's python3-numpy and python3-scipy install) and the python3 on
# PATH that does is used; STICKSLIP_REFERENCE_PYTHON overrides. Without one
# the tests are still registered and fail, saying what to install: CI must
# not pass by skipping them.
set(_reference_dir ${CMAKE_CURRENT_LIST_DIR})
set(STICKSLIP_REFERENCE_CORPUS_DIR ${CMAKE_BINARY_DIR}/reference_corpus
    CACHE PATH "Directory the reference_corpus test fixture writes the corpus to")

if(NOT STICKSLIP_REFERENCE_PYTHON)
  find_package(Python3 COMPONENTS Interpreter QUIET)
  set(_candidates /usr/bin/python3)
  if(Python3_EXECUTABLE)
    list(APPEND _candidates ${Python3_EXECUTABLE})
  endif()
  foreach(_py IN LISTS _candidates)
    if(EXISTS ${_py})
      execute_process(COMMAND ${_py} -c "import numpy, scipy"
                      RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
      if(_rc EQUAL 0)
        set(_found ${_py})
        break()
      endif()
    endif()
  endforeach()
  if(_found)
    set(STICKSLIP_REFERENCE_PYTHON ${_found} CACHE FILEPATH
        "Python 3 with numpy and scipy for tests/reference")
  else()
    message(WARNING "No python3 with numpy and scipy: the reference_* tests will fail. "
                    "Install the Debian packages python3-numpy python3-scipy (scripts/setup.sh does).")
    set(STICKSLIP_REFERENCE_PYTHON /usr/bin/python3)
  endif()
endif()

# Tests run in tests/reference/ (the modules import each other); no .pyc
# files are written into the source tree.
function(stickslip_add_reference_test name)
  add_test(NAME ${name} COMMAND ${STICKSLIP_REFERENCE_PYTHON} ${ARGN}
           WORKING_DIRECTORY ${_reference_dir})
  set_tests_properties(${name} PROPERTIES TIMEOUT 900
                       ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endfunction()

# The simulator against closed forms and conservation laws, one CTest test per
# unittest class so that CTest can run them side by side.
foreach(_class EnergyBalance UpperThreshold StickCurrent DecoupledLinearLimit
               Convergence FrictionLaws Decisions)
  stickslip_add_reference_test(reference_rig.${_class} -m unittest -v test_rig.${_class})
endforeach()

# The simulator against the built stickslip (paper set-up, mu = 1.5 and 2.0;
# viscous cart friction, Stribeck friction, a friction field).
stickslip_add_reference_test(reference_crosscheck -m unittest -v test_crosscheck)
set_property(TEST reference_crosscheck APPEND PROPERTY ENVIRONMENT
             "STICKSLIP_CLI=$<TARGET_FILE:stickslip>")

# The ensemble job against an independent Monte Carlo (numpy's generator, the
# reference simulator; committed in data/independent/ensemble_mc.json).
stickslip_add_reference_test(reference_ensemble -m unittest -v test_ensemble)
set_property(TEST reference_ensemble APPEND PROPERTY ENVIRONMENT
             "STICKSLIP_CLI=$<TARGET_FILE:stickslip>")

# The sweep's Lyapunov estimate against an independent one (the reference
# simulator, committed in data/independent/lyapunov.json).
stickslip_add_reference_test(reference_lyapunov -m unittest -v test_lyapunov)
set_property(TEST reference_lyapunov APPEND PROPERTY ENVIRONMENT
             "STICKSLIP_CLI=$<TARGET_FILE:stickslip>")

# The corpus: lab effects applied to the committed clean trajectories of
# data/independent/ (seconds), then its checks.
stickslip_add_reference_test(reference_corpus_build
  make_corpus.py build --out ${STICKSLIP_REFERENCE_CORPUS_DIR})
set_tests_properties(reference_corpus_build PROPERTIES FIXTURES_SETUP reference_corpus)
stickslip_add_reference_test(reference_corpus_check -m unittest -v test_corpus)
set_property(TEST reference_corpus_check APPEND PROPERTY ENVIRONMENT
             "STICKSLIP_REFERENCE_CORPUS=${STICKSLIP_REFERENCE_CORPUS_DIR}")
set_tests_properties(reference_corpus_check PROPERTIES FIXTURES_REQUIRED reference_corpus)
