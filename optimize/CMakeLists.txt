# stickslip::optimize — voltage design over libsim: profile families, supply
# budgets, stick-time and D-optimal objectives, seeded global search + Ceres
# local refinement. Depends on libsim only; knows nothing of JSON or files
# (those are in cli/).
add_library(stickslip_optimize
  src/profile_family.cc
  src/budget.cc
  src/fisher.cc
  src/design.cc
)
add_library(stickslip::optimize ALIAS stickslip_optimize)
# Exported as stickslip::optimize too (the namespace is added by install(EXPORT)).
set_target_properties(stickslip_optimize PROPERTIES EXPORT_NAME optimize)
target_include_directories(stickslip_optimize PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(stickslip_optimize PUBLIC cxx_std_17)
target_compile_options(stickslip_optimize PRIVATE -Wall -Wextra)
# Ceres, Eigen and OpenMP (used in src/design.cc) stay private: the
# public headers are plain structs.
target_link_libraries(stickslip_optimize
  PUBLIC stickslip::sim
  PRIVATE OpenMP::OpenMP_CXX Ceres::ceres Eigen3::Eigen)
install(TARGETS stickslip_optimize EXPORT stickslipTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
