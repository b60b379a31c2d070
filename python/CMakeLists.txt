# The Python package `stickslip` (included from the top level when pybind11,
# Python 3 and numpy were found): the extension stickslip._core (pybind11,
# over the jobs library) and the pure-Python modules beside it.
#
# The build tree holds an importable package in ${STICKSLIP_PYTHON_PACKAGE_DIR}
# (build/python: PYTHONPATH=build/python python3 -c "import stickslip"); the
# tests use it. `cmake --install build --component python` installs it into
# <prefix>/${STICKSLIP_PYTHON_INSTALL_DIR} (/usr/local/lib/python3.11/dist-packages
# for the default prefix, where Debian's python3 looks for packages a local
# administrator installs); scripts/setup.sh does that.
set(STICKSLIP_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL
    "Directory of the built, importable stickslip package")
set(STICKSLIP_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install --component python` puts the stickslip package, relative to the prefix")

set(_package_files
  __init__.py
  __init__.pyi
  _jobs.py
  _results.py
  _tables.py
  py.typed)
set(_built_files "")
foreach(_file IN LISTS _package_files)
  set(_out ${STICKSLIP_PYTHON_PACKAGE_DIR}/stickslip/${_file})
  add_custom_command(OUTPUT ${_out}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different
            ${CMAKE_CURRENT_SOURCE_DIR}/stickslip/${_file} ${_out}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stickslip/${_file}
    COMMENT "Copying stickslip/${_file} into the build tree's package")
  list(APPEND _built_files ${_out})
endforeach()
add_custom_target(stickslip_python_files ALL DEPENDS ${_built_files})

# NO_EXTRAS: no link-time optimisation of the module (it would not reach the
# static libraries, which hold all the work) and no stripping.
pybind11_add_module(stickslip_python MODULE NO_EXTRAS src/module.cc)
set_target_properties(stickslip_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${STICKSLIP_PYTHON_PACKAGE_DIR}/stickslip)
target_compile_options(stickslip_python PRIVATE -Wall -Wextra)
target_link_libraries(stickslip_python PRIVATE stickslip::jobs)
# The libraries' symbols stay inside the module: another extension that
# links other versions of Ceres, glog or nlohmann_json cannot bind to them.
target_link_options(stickslip_python PRIVATE -Wl,--exclude-libs,ALL)
add_dependencies(stickslip_python stickslip_python_files)

install(TARGETS stickslip_python
        LIBRARY DESTINATION ${STICKSLIP_PYTHON_INSTALL_DIR}/stickslip COMPONENT python)
install(FILES ${_built_files}
        DESTINATION ${STICKSLIP_PYTHON_INSTALL_DIR}/stickslip COMPONENT python)
