# The host library. One static library per module, named appfab_<module> (alias appfab::<module>);
# public headers live in sdk/include/appfab/<module>/.
# Modules in dependency order; a module folder is added once it exists.
set(APPFAB_SDK_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)
set(APPFAB_SDK_MODULES core io color optics usb device camera capture calibration fit recipe perceptual editor)
foreach(module IN LISTS APPFAB_SDK_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
