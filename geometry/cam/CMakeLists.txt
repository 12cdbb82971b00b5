# cam: machine and tool profiles, drop-cutter, roughing/finishing, RML-1 and G-code, verifier.
appfab_add_library(cam
  SOURCES tool.cpp machine.cpp surface.cpp dropcutter.cpp cusp_fill.cpp toolpath.cpp roughing.cpp finishing.cpp
          post.cpp parse_toolpath.cpp verify.cpp
  PUBLIC_LIBS appfab::io nlohmann_json::nlohmann_json
  INCLUDE_DIR ${APPFAB_GEOMETRY_INCLUDE_DIR})

appfab_add_test(cam_tests
  SOURCES tests/tool_test.cpp tests/dropcutter_test.cpp tests/toolpath_test.cpp tests/verify_test.cpp
          tests/surface_test.cpp tests/cusp_fill_test.cpp tests/summary_test.cpp
  LIBS appfab::cam appfab_test_support)

appfab_add_benchmark(bench_cam SOURCES bench/dropcutter_bench.cpp LIBS appfab::cam)

# A designed lens (geometry/lens) through the CAM (needs the lens module).
if(TARGET cam_tests AND TARGET appfab_lens)
  target_sources(cam_tests PRIVATE tests/lens_cam_test.cpp)
  target_link_libraries(cam_tests PRIVATE appfab::lens)
endif()

# The planner's work limits (steps the machine can make, toolpoint bounds).
if(TARGET cam_tests)
  target_sources(cam_tests PRIVATE tests/work_limits_test.cpp)
endif()
