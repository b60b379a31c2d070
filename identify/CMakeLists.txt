# stickslip::identify — fitting model parameters to measured traces with Ceres.
# Depends on libsim and estimation/ only; knows nothing of JSON or files
# (those are in cli/). Ceres, Eigen and glog (Ceres' logging, whose level
# src/fit_solve.cc sets) stay private: the public headers are plain structs.
stickslip_library(stickslip_identify ALIAS identify
  SOURCES src/trace.cc src/random.cc src/synthesize.cc src/trace_problem.cc
          src/uncertainty.cc src/fit_setup.cc src/fit_solve.cc src/fit.cc
          src/sensors.cc src/voltage_fit.cc src/adequacy.cc src/compare.cc
          src/shooting_windows.cc src/shooting_problem.cc src/shooting_solve.cc
          src/shooting_uncertainty.cc src/multiple_shooting.cc src/profile_path.cc
          src/start_scan.cc
  PUBLIC stickslip::estimation stickslip::sim
  PRIVATE Ceres::ceres Eigen3::Eigen glog::glog)
