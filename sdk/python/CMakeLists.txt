# Python bindings (pybind11 + numpy from Debian; docs/python.md). The extension module
# appfab._appfab and the package files land in <build>/python/appfab/, so
#   PYTHONPATH=<build>/python /usr/bin/python3 -c "import appfab"
# works from the build tree; `cmake --install` puts the package in APPFAB_PYTHON_INSTALL_DIR.
# The interpreter is pinned to /usr/bin/python3 (Debian's numpy belongs to it; a `python3` first on
# PATH may be another Python), and pybind11's extras (LTO) are off: they cost minutes on 2 cores.
set(APPFAB_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/appfab)

pybind11_add_module(appfab_python MODULE NO_EXTRAS
  src/module.cpp src/bind_io.cpp src/bind_optics_fit.cpp src/bind_colour.cpp src/bind_geometry.cpp)
set_target_properties(appfab_python PROPERTIES OUTPUT_NAME _appfab
  LIBRARY_OUTPUT_DIRECTORY ${APPFAB_PYTHON_PACKAGE_DIR})
appfab_target_defaults(appfab_python)
target_link_libraries(appfab_python PRIVATE appfab::io appfab::optics appfab::fit appfab::recipe appfab::color
  appfab::lens appfab::cam)

# The pure-Python part of the package, copied beside the module on every build.
set(APPFAB_PYTHON_FILES appfab/__init__.py)
foreach(f IN LISTS APPFAB_PYTHON_FILES)
  add_custom_command(TARGET appfab_python POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${CMAKE_BINARY_DIR}/python/${f})
endforeach()

set(APPFAB_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE PATH
    "Where `cmake --install` puts the appfab Python package (relative to the prefix)")
install(TARGETS appfab_python LIBRARY DESTINATION ${APPFAB_PYTHON_INSTALL_DIR}/appfab COMPONENT python)
install(FILES ${APPFAB_PYTHON_FILES} DESTINATION ${APPFAB_PYTHON_INSTALL_DIR}/appfab COMPONENT python)

# pytest under CTest (python3-pytest), PYTHONPATH to the build tree's package.
if(APPFAB_BUILD_TESTS)
  add_test(NAME python_bindings
           COMMAND ${APPFAB_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_BINARY_DIR}/pytest_python_bindings
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_bindings PROPERTIES TIMEOUT 300 LABELS python
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;APPFAB=$<TARGET_FILE:appfab>;APPFAB_TEST_DATA_DIR=${APPFAB_DATA_DIR}")
endif()
