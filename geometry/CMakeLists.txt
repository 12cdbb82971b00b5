# Geometry: lens design, meshes, toolpaths, granular media. Depends on sdk/core and sdk/io (granular also
# on sdk/optics), never on device code.
set(APPFAB_GEOMETRY_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)
foreach(module lens mesh cam granular)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
