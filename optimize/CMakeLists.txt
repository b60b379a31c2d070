# stickslip::optimize — voltage design over libsim: profile families, supply
# budgets, stick-time and D-optimal objectives, seeded global search + Ceres
# local refinement. Depends on libsim and estimation/ only; knows nothing of
# JSON or files (those are in cli/). Ceres and Eigen stay private: the public
# headers are plain structs.
stickslip_library(stickslip_optimize ALIAS optimize
  SOURCES src/profile_family.cc src/budget.cc src/fisher.cc src/designer.cc
          src/local_search.cc src/design.cc
  PUBLIC stickslip::estimation stickslip::sim
  PRIVATE Ceres::ceres Eigen3::Eigen)
