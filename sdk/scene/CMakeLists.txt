# Scene export for renderers (Mitsuba 3, pbrt-v4): docs/export.md.
appfab_add_library(scene
  SOURCES export.cpp
  PUBLIC_LIBS appfab::core appfab::io appfab::fit appfab::recipe)

appfab_add_test(scene_tests SOURCES tests/export_test.cpp LIBS appfab::scene)
