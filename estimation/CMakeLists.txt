# stickslip::estimation — what parameter fits (identify/) and experiment
# design (optimize/) share: a pool of one HybridSimulator per thread, the
# finite-difference Jacobian of sampled trajectories, and seeded
# low-discrepancy start designs. Depends on libsim only: no Ceres, no Eigen
# (include/stickslip/estimation/sampled_jacobian.h says why it is a library of
# its own). OpenMP (src/simulator_pool.cc) is private: no public header
# includes omp.h.
stickslip_library(stickslip_estimation ALIAS estimation
  SOURCES src/simulator_pool.cc src/sampled_jacobian.cc src/start_design.cc
  PUBLIC stickslip::sim
  PRIVATE OpenMP::OpenMP_CXX)
