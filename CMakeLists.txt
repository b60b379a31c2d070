cmake_minimum_required(VERSION 3.20)
project(stickslip VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STICKSLIP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(STICKSLIP_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_package(SUNDIALS CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Ceres CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
# Ceres logs through glog; identify/ sets its level (libgoogle-glog-dev, a
# dependency of libceres-dev).
find_package(glog CONFIG REQUIRED)

include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/StickslipLibrary.cmake)
add_subdirectory(libsim)
add_subdirectory(estimation)
add_subdirectory(identify)
add_subdirectory(optimize)
add_subdirectory(cli)

if(STICKSLIP_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(STICKSLIP_BUILD_BENCH)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(bench)
endif()
