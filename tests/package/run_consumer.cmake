# cmake -P script behind the package_consumer test (tests/package/tests.cmake).
#   STICKSLIP_BUILD_DIR   the stickslip build tree to install
#   CONSUMER_SOURCE_DIR   tests/package/consumer
#   WORK_DIR              scratch directory inside the build tree (recreated)
#   CONFIG                build configuration ("" for single-config generators)
#   GENERATOR, CXX_COMPILER, CXX_COMPILER_LAUNCHER   as in the stickslip build
# Every step must succeed; the first failure ends the script with its output.
foreach(var STICKSLIP_BUILD_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT CONFIG)
  set(CONFIG Release)
endif()

set(prefix ${WORK_DIR}/install)
set(consumer_build ${WORK_DIR}/consumer-build)
# A fresh prefix and consumer build: the test sees only what this build installs.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status
                  OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "package test: ${what} failed (${status}):\n${out}")
  endif()
  message(STATUS "package test: ${what}: ok")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

run_step("cmake --install into ${prefix}"
  ${CMAKE_COMMAND} --install ${STICKSLIP_BUILD_DIR} --prefix ${prefix} --config ${CONFIG})

set(configure_args -S ${CONSUMER_SOURCE_DIR} -B ${consumer_build} -G ${GENERATOR}
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=${CONFIG}
  -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
if(CXX_COMPILER_LAUNCHER)
  list(APPEND configure_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_COMPILER_LAUNCHER})
endif()
run_step("configuring the consumer" ${CMAKE_COMMAND} ${configure_args})
run_step("building the consumer" ${CMAKE_COMMAND} --build ${consumer_build} --config ${CONFIG})

# The executables' location under a single- or multi-config generator.
foreach(name app app_identify_optimize)
  set(exe ${consumer_build}/${name})
  if(NOT EXISTS ${exe})
    set(exe ${consumer_build}/${CONFIG}/${name})
  endif()
  run_step("running ${name}" ${exe})
  message("${step_output}")
endforeach()
