# Every third-party dependency comes from a Debian 12 package; scripts/setup installs them all.
# A missing one stops the configure step with the name of the package to install.
find_package(PkgConfig QUIET)

macro(appfab_require found_var what debian_pkg)
  if(NOT ${found_var})
    message(FATAL_ERROR "appfab: ${what} not found. Install the Debian package '${debian_pkg}' "
                        "(or run scripts/setup, which installs every package appfab needs).")
  endif()
endmacro()

set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)

find_package(Eigen3 3.3 CONFIG QUIET)
appfab_require(Eigen3_FOUND "Eigen 3" libeigen3-dev)

find_package(Ceres CONFIG QUIET)
appfab_require(Ceres_FOUND "Ceres Solver" libceres-dev)

find_package(nlohmann_json 3 CONFIG QUIET)
appfab_require(nlohmann_json_FOUND "nlohmann-json" nlohmann-json3-dev)

find_package(CLI11 CONFIG QUIET)
appfab_require(CLI11_FOUND "CLI11" libcli11-dev)

find_package(PNG QUIET)
appfab_require(PNG_FOUND "libpng" libpng-dev)

find_package(OpenEXR CONFIG QUIET)
appfab_require(OpenEXR_FOUND "OpenEXR" libopenexr-dev)

# CGAL 5.5 is header-only; it needs GMP and MPFR.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL CONFIG QUIET)
appfab_require(CGAL_FOUND "CGAL" libcgal-dev)

if(NOT PkgConfig_FOUND)
  message(FATAL_ERROR "appfab: pkg-config not found. Install the Debian package 'pkg-config'.")
endif()
pkg_check_modules(LIBUSB QUIET IMPORTED_TARGET libusb-1.0)
appfab_require(LIBUSB_FOUND "libusb-1.0" libusb-1.0-0-dev)
pkg_check_modules(HIDAPI QUIET IMPORTED_TARGET hidapi-libusb)
appfab_require(HIDAPI_FOUND "hidapi" libhidapi-dev)
pkg_check_modules(GPIODCXX QUIET IMPORTED_TARGET libgpiodcxx)
appfab_require(GPIODCXX_FOUND "libgpiod (C++ binding)" libgpiod-dev)

if(APPFAB_BUILD_TESTS)
  find_package(GTest QUIET)
  appfab_require(GTest_FOUND "GoogleTest" libgtest-dev)
  include(GoogleTest)
endif()
if(APPFAB_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  appfab_require(benchmark_FOUND "Google Benchmark" libbenchmark-dev)
endif()

# Optional: Open MPI (libopenmpi-dev, openmpi-bin) for `appfab ... --mpi` (sdk/mpi, docs/mpi.md).
# Without it the build is complete but for that flag, and the MPI tests are not registered.
option(APPFAB_WITH_MPI "Build the MPI executor and `appfab ... --mpi` when MPI is found" ON)
set(APPFAB_MPI OFF)
if(APPFAB_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
    set(APPFAB_MPI ON)
    message(STATUS "appfab: MPI ${MPI_CXX_VERSION} found (${MPIEXEC_EXECUTABLE}): `appfab ... --mpi` and the mpirun tests are built")
  else()
    message(STATUS "appfab: MPI not found (install libopenmpi-dev and openmpi-bin): no `--mpi`, the mpirun tests are not registered")
  endif()
else()
  message(STATUS "appfab: APPFAB_WITH_MPI=OFF: no `--mpi`, the mpirun tests are not registered")
endif()
