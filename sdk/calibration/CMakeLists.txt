appfab_add_library(calibration
  SOURCES calibration.cpp pipeline.cpp virtual_instrument.cpp
  PUBLIC_LIBS appfab::capture appfab::camera appfab::optics nlohmann_json::nlohmann_json)

appfab_add_test(calibration_tests
  SOURCES tests/calibration_test.cpp tests/virtual_instrument_test.cpp
  LIBS appfab::calibration appfab_test_support)
if(TARGET calibration_tests)
  add_dependencies(calibration_tests appfab_fw_sim)  # the virtual instrument runs the sim firmware
endif()

# Limits of a virtual sample's numbers.
if(TARGET calibration_tests)
  target_sources(calibration_tests PRIVATE tests/limits_test.cpp tests/spectral_sample_test.cpp)
endif()
