cmake_minimum_required(VERSION 3.20)
project(stickslip VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STICKSLIP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(STICKSLIP_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(STICKSLIP_MPI "Distribute jobs over MPI processes (mpirun -np K stickslip run ...) when MPI is found" ON)
# Sanitizers for every target of this build directory: a comma-separated
# -fsanitize list, e.g. "address,undefined" (scripts/setup.sh sanitize) or
# "thread" (scripts/setup.sh tsan). Empty: none.
set(STICKSLIP_SANITIZE "" CACHE STRING "Sanitizers for every target (-fsanitize=...)")
# libFuzzer targets in fuzz/ (clang only; scripts/setup.sh fuzz): every
# target is built with fuzzer instrumentation and ASan + UBSan.
option(STICKSLIP_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(STICKSLIP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "STICKSLIP_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(STICKSLIP_SANITIZE STREQUAL "")
    set(STICKSLIP_SANITIZE "address,undefined")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(NOT STICKSLIP_SANITIZE STREQUAL "")
  # Reports stop the program (no recovery), and stacks are readable.
  add_compile_options(-fsanitize=${STICKSLIP_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${STICKSLIP_SANITIZE})
endif()

find_package(SUNDIALS CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Ceres CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
# Ceres logs through glog; identify/ sets its level (libgoogle-glog-dev, a
# dependency of libceres-dev).
find_package(glog CONFIG REQUIRED)
# MPI (Open MPI: libopenmpi-dev, openmpi-bin), optional: the CLI's
# distributed runs (cli/distributed.cc), nothing else. MPI implementations
# ship no CMake CONFIG package, so this is CMake's own FindMPI module, which
# asks the mpicxx wrapper for flags. Without it (or with STICKSLIP_MPI OFF)
# the same sources build a stickslip that runs on one process.
if(STICKSLIP_MPI)
  # The C API from C++; the deprecated MPI-2 C++ bindings are not used.
  set(MPI_CXX_SKIP_MPICXX TRUE)
  find_package(MPI COMPONENTS CXX)
endif()
if(STICKSLIP_MPI AND MPI_CXX_FOUND)
  set(STICKSLIP_HAVE_MPI TRUE)
  message(STATUS "stickslip: MPI found (${MPIEXEC_EXECUTABLE}); distributed runs enabled")
else()
  set(STICKSLIP_HAVE_MPI FALSE)
  message(STATUS "stickslip: MPI not used; stickslip runs on one process")
endif()

# Install directories (lib/, include/, bin/ under the prefix); included before
# the libraries so that their install(TARGETS) calls use them.
include(GNUInstallDirs)

include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/StickslipLibrary.cmake)
add_subdirectory(libsim)
add_subdirectory(estimation)
add_subdirectory(uq)
add_subdirectory(identify)
add_subdirectory(optimize)
add_subdirectory(cli)

# The CMake package: `cmake --install` writes stickslipTargets.cmake (the
# export set stickslip::sim, stickslip::estimation, stickslip::uq,
# stickslip::identify, stickslip::optimize, filled
# by the install(TARGETS) calls of the libraries) and stickslipConfig.cmake +
# stickslipConfigVersion.cmake, so that another project can
# find_package(stickslip CONFIG). tests/package/ checks it end to end.
include(CMakePackageConfigHelpers)
set(STICKSLIP_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/stickslip)
get_target_property(_stickslip_sim_type stickslip_sim TYPE)
if(_stickslip_sim_type STREQUAL "STATIC_LIBRARY")
  set(STICKSLIP_LIBRARY_KIND static)
  set(STICKSLIP_STATIC_LIBRARIES TRUE)
else()
  set(STICKSLIP_LIBRARY_KIND shared)
  set(STICKSLIP_STATIC_LIBRARIES FALSE)
endif()
configure_package_config_file(cmake/stickslipConfig.cmake.in
  ${PROJECT_BINARY_DIR}/stickslipConfig.cmake
  INSTALL_DESTINATION ${STICKSLIP_INSTALL_CMAKEDIR})
# 0.y.z: a new minor version may change the API, so only the same minor
# version is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/stickslipConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(EXPORT stickslipTargets NAMESPACE stickslip::
        DESTINATION ${STICKSLIP_INSTALL_CMAKEDIR})
install(FILES ${PROJECT_BINARY_DIR}/stickslipConfig.cmake
              ${PROJECT_BINARY_DIR}/stickslipConfigVersion.cmake
        DESTINATION ${STICKSLIP_INSTALL_CMAKEDIR})

if(STICKSLIP_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(STICKSLIP_BUILD_BENCH)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(bench)
endif()
if(STICKSLIP_FUZZ)
  add_subdirectory(fuzz)
endif()
