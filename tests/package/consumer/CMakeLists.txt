# A project outside stickslip that uses its installed CMake package, as a
# downstream user would. Configured, built and run by the package_consumer
# test (tests/package/run_consumer.cmake) with CMAKE_PREFIX_PATH = the
# install prefix.
cmake_minimum_required(VERSION 3.20)
project(stickslip_consumer LANGUAGES CXX)

find_package(stickslip CONFIG REQUIRED)
foreach(target stickslip::sim stickslip::estimation stickslip::uq stickslip::identify stickslip::optimize)
  if(NOT TARGET ${target})
    message(FATAL_ERROR "find_package(stickslip) did not define ${target}")
  endif()
endforeach()

# The simulator alone: one simulation against a closed-form fact.
add_executable(app main.cc)
target_link_libraries(app stickslip::sim)

# The two libraries with private Ceres, Eigen and OpenMP dependencies: one
# small fit and one voltage measurement, so that their link interfaces are
# resolved and linked, not only declared.
add_executable(app_identify_optimize identify_optimize.cc)
target_link_libraries(app_identify_optimize stickslip::identify stickslip::optimize)
