appfab_add_library(capture
  SOURCES hdr.cpp session.cpp runner.cpp replay_camera.cpp firmware_capture.cpp
  PUBLIC_LIBS appfab::camera appfab::device)

appfab_add_test(capture_tests
  SOURCES tests/hdr_test.cpp tests/session_test.cpp tests/firmware_capture_test.cpp
  LIBS appfab::capture appfab_test_support)
if(TARGET capture_tests)
  add_dependencies(capture_tests appfab_fw_sim)  # firmware captures run the sim firmware
endif()

appfab_add_benchmark(bench_hdr SOURCES tests/bench_hdr.cpp LIBS appfab::capture)
