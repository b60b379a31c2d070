# stickslip::identify — fitting model parameters to measured traces with Ceres.
# Depends on libsim only; knows nothing of JSON or files (those are in cli/).
add_library(stickslip_identify
  src/trace.cc
  src/random.cc
  src/synthesize.cc
  src/start_design.cc
  src/trace_problem.cc
  src/uncertainty.cc
  src/fit.cc
)
add_library(stickslip::identify ALIAS stickslip_identify)
# Exported as stickslip::identify too (the namespace is added by install(EXPORT)).
set_target_properties(stickslip_identify PROPERTIES EXPORT_NAME identify)
target_include_directories(stickslip_identify PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(stickslip_identify PUBLIC cxx_std_17)
target_compile_options(stickslip_identify PRIVATE -Wall -Wextra)
# Ceres, Eigen and OpenMP (used in src/trace_problem.cc) stay private: the
# public headers are plain structs.
target_link_libraries(stickslip_identify
  PUBLIC stickslip::sim
  PRIVATE OpenMP::OpenMP_CXX Ceres::ceres Eigen3::Eigen)
install(TARGETS stickslip_identify EXPORT stickslipTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
