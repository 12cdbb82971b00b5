# The Python bindings (sdk/python, docs/python.md): an option, ON when Debian's pybind11 (pybind11-dev)
# and numpy for /usr/bin/python3 (python3-numpy) are found; the default build works without them.
# The bindings link geometry (lens, cam), so they are added after it.
if(NOT DEFINED PYTHON_EXECUTABLE)
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the bindings are built for")
endif()
set(APPFAB_PYTHON_EXECUTABLE ${PYTHON_EXECUTABLE})
set(_appfab_python_found OFF)
if(EXISTS ${PYTHON_EXECUTABLE})
  find_package(pybind11 2.10 CONFIG QUIET)
  if(pybind11_FOUND)
    execute_process(COMMAND ${PYTHON_EXECUTABLE} -c "import numpy" RESULT_VARIABLE _appfab_numpy_rc
                    OUTPUT_QUIET ERROR_QUIET)
    if(_appfab_numpy_rc EQUAL 0)
      set(_appfab_python_found ON)
    endif()
  endif()
endif()
# Not with the sanitizers: an ASan-instrumented extension cannot be loaded into an uninstrumented
# python3 ("ASan runtime does not come first"); the release build tests the bindings.
set(_appfab_python_default ${_appfab_python_found})
if(APPFAB_SANITIZE)
  set(_appfab_python_default OFF)
endif()
option(APPFAB_PYTHON "Build the Python bindings (sdk/python; needs pybind11-dev, python3-numpy)"
       ${_appfab_python_default})
if(APPFAB_PYTHON)
  if(NOT _appfab_python_found)
    message(FATAL_ERROR "appfab: APPFAB_PYTHON=ON needs pybind11 and numpy for ${PYTHON_EXECUTABLE}. "
                        "Install the Debian packages 'pybind11-dev' 'python3-dev' 'python3-numpy'.")
  endif()
  add_subdirectory(sdk/python)
  message(STATUS "appfab: Python bindings ON (${PYTHON_EXECUTABLE}; package in ${CMAKE_BINARY_DIR}/python)")
else()
  message(STATUS "appfab: Python bindings OFF")
endif()
