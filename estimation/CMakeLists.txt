# stickslip::estimation — what parameter fits (identify/) and experiment
# design (optimize/) share: the finite-difference Jacobian of sampled
# trajectories and seeded low-discrepancy start designs, on libsim's pool of
# one HybridSimulator per thread (stickslip/simulator_pool.h). Depends on
# libsim only: no Ceres, no Eigen (include/stickslip/estimation/
# sampled_jacobian.h says why it is a library of its own).
stickslip_library(stickslip_estimation ALIAS estimation
  SOURCES src/sampled_jacobian.cc src/start_design.cc
  PUBLIC stickslip::sim)
