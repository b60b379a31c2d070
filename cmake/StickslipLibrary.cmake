# stickslip_library(<target> ALIAS <name> SOURCES <src>... [PUBLIC <lib>...]
#                   [PRIVATE <lib>...])
#
# One library of the project, built from the calling directory: target
# <target> with alias stickslip::<name>, public headers in ./include
# (installed as they are), C++17, -Wall -Wextra, in the stickslipTargets
# export set.
function(stickslip_library target)
  cmake_parse_arguments(ARG "" "ALIAS" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(${target} ${ARG_SOURCES})
  add_library(stickslip::${ARG_ALIAS} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  install(TARGETS ${target} EXPORT stickslipTargets)
  install(DIRECTORY include/ DESTINATION include)
endfunction()
