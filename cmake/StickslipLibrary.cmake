# stickslip_library(<target> ALIAS <name> SOURCES <src>... [PUBLIC <lib>...]
#                   [PRIVATE <lib>...])
#
# One library of the project, built from the calling directory: target
# <target> with alias and export name stickslip::<name>, public headers in
# ./include (installed as they are), C++17, -Wall -Wextra, in the
# stickslipTargets export set. Needs GNUInstallDirs.
function(stickslip_library target)
  cmake_parse_arguments(ARG "" "ALIAS" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(${target} ${ARG_SOURCES})
  add_library(stickslip::${ARG_ALIAS} ALIAS ${target})
  # The namespace stickslip:: is added by install(EXPORT).
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_ALIAS})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  install(TARGETS ${target} EXPORT stickslipTargets)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
