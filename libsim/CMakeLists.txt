add_library(stickslip_sim
  src/format.cc
  src/model.cc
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
  src/sweep.cc
)
add_library(stickslip::sim ALIAS stickslip_sim)
target_include_directories(stickslip_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(stickslip_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(stickslip_sim PUBLIC cxx_std_17)
target_compile_options(stickslip_sim PRIVATE -Wall -Wextra)
target_link_libraries(stickslip_sim
  PUBLIC OpenMP::OpenMP_CXX
  PRIVATE SUNDIALS::arkode_shared SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
install(TARGETS stickslip_sim EXPORT stickslipTargets)
install(DIRECTORY include/ DESTINATION include)
install(EXPORT stickslipTargets NAMESPACE stickslip:: DESTINATION lib/cmake/stickslip)
