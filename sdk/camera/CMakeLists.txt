appfab_add_library(camera
  SOURCES camera.cpp device_geometry.cpp led_spectrum.cpp records.cpp virtual_camera.cpp v4l2_camera.cpp
  PUBLIC_LIBS appfab::core appfab::io nlohmann_json::nlohmann_json)

appfab_add_test(camera_tests
  SOURCES tests/device_geometry_test.cpp tests/led_spectrum_test.cpp tests/virtual_camera_test.cpp
          tests/v4l2_test.cpp
  LIBS appfab::camera appfab_test_support)
