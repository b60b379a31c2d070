# stickslip::uq — uncertainty propagation: input distributions (inverse-CDF
# sampling with Boost.Math's quantiles), counter-based random streams
# (Random123's Philox), randomised quasi-Monte Carlo points (Boost.Random's
# Sobol, Halton), ensembles as a pure function of (problem, sample index),
# and streaming statistics. No JSON, no files. Boost and Random123 are
# header-only and used in src/ only: no public header includes them, so a
# consumer of the installed package needs neither.
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED
  DOC "Random123 headers (Debian librandom123-dev)")
find_package(Boost 1.70 CONFIG REQUIRED)
stickslip_library(stickslip_uq ALIAS uq
  SOURCES src/distribution.cc src/random_stream.cc src/qmc.cc src/statistics.cc
          src/ensemble.cc src/random_field.cc
  PUBLIC stickslip::estimation)
target_include_directories(stickslip_uq SYSTEM PRIVATE ${RANDOM123_INCLUDE_DIR}
                           ${Boost_INCLUDE_DIRS})
