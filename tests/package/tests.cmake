# The installed CMake package, end to end (included from tests/CMakeLists.txt):
# `cmake --install` of this build into build/package_test/install, then the
# project in consumer/ is configured against it with
# find_package(stickslip CONFIG REQUIRED), built and run; its exit status is
# the test's. Needs the whole build (the install step installs every target),
# as `bash scripts/setup.sh test` does. Takes ~15-30 s, most of it CMake
# finding SUNDIALS, Ceres and Eigen for the consumer and compiling main.cc.
add_test(NAME package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSTICKSLIP_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_LIST_DIR}/consumer
    -DWORK_DIR=${PROJECT_BINARY_DIR}/package_test
    -DCONFIG=$<CONFIG>
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DCXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
    -P ${CMAKE_CURRENT_LIST_DIR}/run_consumer.cmake)
# 180 s: three times the < 60 s the test is meant to take, for a loaded machine.
set_tests_properties(package_consumer PROPERTIES LABELS package TIMEOUT 180)
