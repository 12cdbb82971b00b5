# cam: machine and tool profiles, drop-cutter, roughing/finishing, RML-1 and G-code, verifier.
appfab_add_library(cam
  SOURCES tool.cpp machine.cpp surface.cpp dropcutter.cpp cusp_fill.cpp toolpath.cpp roughing.cpp finishing.cpp
          post.cpp parse_toolpath.cpp verify.cpp
  PUBLIC_LIBS appfab::io nlohmann_json::nlohmann_json
  INCLUDE_DIR ${APPFAB_GEOMETRY_INCLUDE_DIR})

appfab_add_test(cam_tests
  SOURCES tests/tool_test.cpp tests/dropcutter_test.cpp tests/toolpath_test.cpp tests/verify_test.cpp
          tests/surface_test.cpp tests/cli_test.cpp tests/cusp_fill_test.cpp
  LIBS appfab::cam appfab_test_support)
if(TARGET cam_tests)
  add_dependencies(cam_tests appfab)
endif()

appfab_add_benchmark(bench_cam SOURCES bench/dropcutter_bench.cpp LIBS appfab::cam)

# LinuxCNC's standalone rs274 interpreter, unpacked (never installed) by scripts/fetch-rs274 (run by
# scripts/setup) into <repo>/.cache/rs274. The test is always registered; it looks for the tree when
# it runs and reports itself SKIPPED (exit 77), saying how to get it, when the tree is missing.
set(APPFAB_RS274_ROOT "${PROJECT_SOURCE_DIR}/.cache/rs274" CACHE PATH
    "dpkg -x of linuxcnc-uspace + libboost-python1.74.0 (scripts/fetch-rs274)")
if(APPFAB_BUILD_TESTS)
  add_test(NAME cam_gcode_rs274
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/rs274_check.sh $<TARGET_FILE:appfab> ${APPFAB_RS274_ROOT})
  set_tests_properties(cam_gcode_rs274 PROPERTIES TIMEOUT 120 LABELS cam SKIP_RETURN_CODE 77)
endif()

# The lens issue's output through the CAM (needs the lens module).
if(TARGET cam_tests AND TARGET appfab_lens)
  target_sources(cam_tests PRIVATE tests/lens_cam_test.cpp)
  target_link_libraries(cam_tests PRIVATE appfab::lens)
endif()

# The planner's work limits (steps the machine can make, toolpoint bounds).
if(TARGET cam_tests)
  target_sources(cam_tests PRIVATE tests/work_limits_test.cpp)
endif()
