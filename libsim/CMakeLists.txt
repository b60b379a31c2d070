add_library(stickslip_sim
  src/format.cc
  src/model.cc
  src/friction.cc
  src/voltage.cc
  src/trajectory.cc
  src/scenario.cc
  src/hybrid_simulator.cc
  src/automaton.cc
  src/hybrid_loop.cc
  src/integrator_set.cc
  src/energy_ledger.cc
  src/recorder.cc
  src/integrators/sundials_base.cc
  src/integrators/cvode.cc
  src/integrators/arkode.cc
  src/sensitivity.cc
  src/simulator_pool.cc
  src/sweep.cc
)
add_library(stickslip::sim ALIAS stickslip_sim)
# Exported as stickslip::sim too (the namespace is added by install(EXPORT)).
set_target_properties(stickslip_sim PROPERTIES EXPORT_NAME sim)
target_include_directories(stickslip_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(stickslip_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(stickslip_sim PUBLIC cxx_std_17)
target_compile_options(stickslip_sim PRIVATE -Wall -Wextra)
# OpenMP is private: only src/simulator_pool.cc uses it, no public header includes
# omp.h. (A static library still passes it on to the link as $<LINK_ONLY:>.)
target_link_libraries(stickslip_sim
  PRIVATE OpenMP::OpenMP_CXX
          SUNDIALS::arkode_shared SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
install(TARGETS stickslip_sim EXPORT stickslipTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
