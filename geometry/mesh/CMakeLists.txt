# Closed solids (CGAL checks in one translation unit: check.cpp), binary STL and OBJ writers.
appfab_add_library(mesh
  SOURCES solid.cpp check.cpp
  INCLUDE_DIR ${APPFAB_GEOMETRY_INCLUDE_DIR}
  PUBLIC_LIBS appfab::core appfab::io
  PRIVATE_LIBS CGAL::CGAL)
# The self-intersection test runs CGAL's sequential code on xy tiles, several tiles at a time on
# std::threads (check.cpp): no oneTBB needed.
find_package(Threads REQUIRED)
target_link_libraries(appfab_mesh PRIVATE Threads::Threads)

appfab_add_test(mesh_tests SOURCES tests/solid_test.cpp LIBS appfab::mesh)
# The independent mesh checker (Debian admesh): the STL test runs it when it is installed.
find_program(APPFAB_ADMESH_EXE admesh)
if(APPFAB_ADMESH_EXE AND TARGET mesh_tests)
  target_compile_definitions(mesh_tests PRIVATE APPFAB_ADMESH="${APPFAB_ADMESH_EXE}")
endif()

# read_mesh (mesh/read.h): STL and OBJ through CGAL's readers, for `appfab export --mesh`.
target_sources(appfab_mesh PRIVATE read.cpp)
