# `cmake --install <build> --prefix P`: the SDK's host libraries (static), their public headers, the
# CMake package (find_package(appfab): appfabConfig.cmake, its version file and the exported targets
# appfab::<module>), a pkg-config file (appfab.pc) and the shipped data in P/share/appfab/data, where
# an installed library looks for it (sdk/core/paths.cpp). README.md, "Installing"; docs/mpi.md.
# Installed: the modules below and what they need. The instrument side (device, usb, capture,
# calibration: firmware libraries, libusb, hidapi) and geometry/ stay in the build tree.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(APPFAB_INSTALL_MODULES core io color optics camera fit recipe perceptual)
if(TARGET appfab_mpi)
  list(APPEND APPFAB_INSTALL_MODULES mpi)
endif()

set(_targets "")
foreach(m IN LISTS APPFAB_INSTALL_MODULES)
  list(APPEND _targets appfab_${m})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/sdk/include/appfab/${m} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/appfab)
endforeach()
install(TARGETS ${_targets} EXPORT appfabTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT appfabTargets NAMESPACE appfab:: FILE appfabTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/appfab)
install(DIRECTORY ${APPFAB_DATA_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/appfab/data)

set(APPFAB_PACKAGE_WITH_MPI ${APPFAB_MPI})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/appfabConfig.cmake.in
  ${CMAKE_BINARY_DIR}/package/appfabConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/appfab
  PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/package/appfabConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/package/appfabConfig.cmake ${CMAKE_BINARY_DIR}/package/appfabConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/appfab)

# appfab.pc names the prefix given at install time (`--prefix P`), so it is written then. Static
# libraries, dependents first; the MPI executor is for CMake consumers only (it needs mpicxx's flags).
set(_pc_libs "")
foreach(m perceptual recipe fit camera optics color io core)
  string(APPEND _pc_libs " -lappfab_${m}")
endforeach()
string(APPEND _pc_libs " -lceres -lglog")
if(APPFAB_SANITIZE)
  string(APPEND _pc_libs " -fsanitize=address,undefined")  # the libraries were built with them
endif()
install(CODE "
  set(_prefix \"\${CMAKE_INSTALL_PREFIX}\")
  file(WRITE \"\${CMAKE_BINARY_DIR}/package/appfab.pc.tmp\"
\"prefix=\${_prefix}
libdir=\\\${prefix}/${CMAKE_INSTALL_LIBDIR}
includedir=\\\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}
datadir=\\\${prefix}/${CMAKE_INSTALL_DATADIR}/appfab/data

Name: appfab
Description: appfab SDK: optics (Monte Carlo, rho table, quantized diffusion), fitting, recipes, colour
Version: ${PROJECT_VERSION}
Requires: eigen3 nlohmann_json libpng OpenEXR
Cflags: -I\\\${includedir} -std=c++20
Libs: -L\\\${libdir}${_pc_libs} -pthread
\")
  file(INSTALL \"\${CMAKE_BINARY_DIR}/package/appfab.pc.tmp\" DESTINATION \"\${_prefix}/${CMAKE_INSTALL_LIBDIR}/pkgconfig\"
       RENAME appfab.pc)
")
