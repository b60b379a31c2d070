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
# distributed runs (cli/mpi_transport.cc), nothing else. MPI implementations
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

# The Python package (python/: `import stickslip`), a pybind11 module over
# the jobs library. It is built for Debian's interpreter, /usr/bin/python3,
# whose python3-numpy it needs (another python3 first on PATH, e.g. pyenv's,
# may lack numpy). A shared module cannot hold position-dependent code, so
# with the package every library is compiled -fPIC; -fno-semantic-interposition
# keeps the optimisations of -fPIE (nothing interposes their symbols: the
# module hides them, the executables link them statically).
option(STICKSLIP_PYTHON "Build the Python package (import stickslip; needs pybind11-dev, python3-numpy)" ON)
set(STICKSLIP_HAVE_PYTHON FALSE)
if(STICKSLIP_PYTHON)
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
        "Python 3 the stickslip package is built for (Debian's, with python3-numpy)")
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG)
  endif()
  set(_python_missing "")
  if(NOT Python3_FOUND)
    set(_python_missing "Python 3 headers (python3-dev)")
  elseif(NOT pybind11_FOUND)
    set(_python_missing "pybind11 (pybind11-dev)")
  else()
    execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy"
                    RESULT_VARIABLE _numpy_rc OUTPUT_QUIET ERROR_QUIET)
    if(NOT _numpy_rc EQUAL 0)
      set(_python_missing "numpy for ${Python3_EXECUTABLE} (python3-numpy)")
    endif()
  endif()
  if(_python_missing STREQUAL "")
    set(STICKSLIP_HAVE_PYTHON TRUE)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    add_compile_options(-fno-semantic-interposition)
    message(STATUS "stickslip: Python package for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")
  else()
    message(WARNING "stickslip: no Python package: ${_python_missing} not found. "
                    "Install it (scripts/setup.sh does) or configure with -DSTICKSLIP_PYTHON=OFF.")
  endif()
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
if(STICKSLIP_HAVE_PYTHON)
  add_subdirectory(python)
endif()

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
