# appfab — computational appearance fabrication toolkit.
# One build: `cmake -S . -B build && cmake --build build` puts every executable in build/bin/.
cmake_minimum_required(VERSION 3.25)
project(appfab VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)

# A firmware cross build of one board (the firmware-* presets: arm-none-eabi toolchain). Only that
# board's image is configured; the host parts below need the host compiler.
set(APPFAB_FIRMWARE_BOARD "" CACHE STRING "Cross-build only this firmware board (e.g. mps2-an386)")
if(APPFAB_FIRMWARE_BOARD)
  if(NOT CMAKE_CROSSCOMPILING)
    message(FATAL_ERROR "appfab: APPFAB_FIRMWARE_BOARD=${APPFAB_FIRMWARE_BOARD} needs the cross toolchain: "
                        "use `cmake --preset firmware-${APPFAB_FIRMWARE_BOARD}`")
  endif()
  add_subdirectory(firmware/boards/${APPFAB_FIRMWARE_BOARD})
  return()
endif()

option(APPFAB_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(APPFAB_BUILD_TESTS "Build the GoogleTest suites and register them with CTest" ON)
option(APPFAB_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(APPFAB_FIRMWARE_CROSS "Drive the firmware cross builds when arm-none-eabi-gcc is installed" ON)

include(AppfabCompilerLauncher)
include(AppfabWarnings)
include(AppfabDependencies)
include(AppfabVersion)
include(AppfabLibrary)

if(APPFAB_BUILD_TESTS)
  enable_testing()
endif()

# Data shipped with the project (CIE tables in data/color/, ρ tables, machine profiles, examples).
set(APPFAB_DATA_DIR ${CMAKE_SOURCE_DIR}/data CACHE PATH "Project data directory")

# Order follows the dependency arrows: firmware/core (compiler only) -> sdk -> geometry -> host_tools.
if(APPFAB_BUILD_TESTS)
  add_subdirectory(tests/support)  # helpers every test links, module unit tests included
endif()
add_subdirectory(firmware)
add_subdirectory(sdk)
add_subdirectory(geometry)
add_subdirectory(host_tools)
include(AppfabPython)  # sdk/python: the bindings, when pybind11 and numpy are found (docs/python.md)
add_subdirectory(hil)
add_subdirectory(tests)

# cmake --install: libraries, headers, CMake package, pkg-config file, data (cmake/AppfabInstall.cmake).
include(AppfabInstall)
