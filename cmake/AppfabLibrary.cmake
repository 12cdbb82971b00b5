# appfab_add_library(<module> SOURCES ... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...] [INCLUDE_DIR dir])
# Creates the static library appfab_<module> with alias appfab::<module>, the SDK include dir as its
# public include path (plus INCLUDE_DIR, e.g. geometry/include) and the project's warning/sanitizer settings.
include(GNUInstallDirs)  # CMAKE_INSTALL_INCLUDEDIR of the installed targets

function(appfab_add_library module)
  cmake_parse_arguments(L "" "INCLUDE_DIR" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(appfab_${module} STATIC ${L_SOURCES})
  add_library(appfab::${module} ALIAS appfab_${module})
  # The source-tree headers when built here, <prefix>/include when installed (cmake/AppfabInstall.cmake).
  target_include_directories(appfab_${module} PUBLIC $<BUILD_INTERFACE:${APPFAB_SDK_INCLUDE_DIR}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(L_INCLUDE_DIR)
    target_include_directories(appfab_${module} PUBLIC $<BUILD_INTERFACE:${L_INCLUDE_DIR}>)
  endif()
  set_target_properties(appfab_${module} PROPERTIES EXPORT_NAME ${module})  # appfab::<module> when installed
  target_link_libraries(appfab_${module} PUBLIC ${L_PUBLIC_LIBS} PRIVATE ${L_PRIVATE_LIBS})
  appfab_target_defaults(appfab_${module})
  if(APPFAB_SANITIZE)
    target_link_options(appfab_${module} INTERFACE -fsanitize=address,undefined)
  endif()
endfunction()
