# Cross-module and end-to-end tests. Unit tests sit beside their modules (<module>/tests/).
if(NOT APPFAB_BUILD_TESTS)
  return()
endif()
add_library(appfab_test_support STATIC support/run_command.cpp)
target_include_directories(appfab_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
appfab_target_defaults(appfab_test_support)
target_compile_definitions(appfab_test_support PRIVATE APPFAB_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin")

appfab_add_test(cli_tests SOURCES cli/cli_test.cpp LIBS appfab_test_support nlohmann_json::nlohmann_json)
add_dependencies(cli_tests appfab)

appfab_add_test(device_cli_tests SOURCES cli/device_cli_test.cpp LIBS appfab_test_support nlohmann_json::nlohmann_json
  LABELS device)
add_dependencies(device_cli_tests appfab appfab_fw_sim)
target_compile_definitions(device_cli_tests PRIVATE APPFAB_TEST_DATA_DIR="${APPFAB_DATA_DIR}")

# Outputs never replace inputs; failed runs leave no outputs (host_tools/appfab/outputs.h).
appfab_add_test(outputs_cli_tests SOURCES cli/outputs_cli_test.cpp LIBS appfab_test_support)
add_dependencies(outputs_cli_tests appfab)
target_compile_definitions(outputs_cli_tests PRIVATE APPFAB_TEST_DATA_DIR="${APPFAB_DATA_DIR}")

appfab_add_test(device_list_cli_tests SOURCES cli/device_list_cli_test.cpp
  LIBS appfab_test_support nlohmann_json::nlohmann_json)
add_dependencies(device_list_cli_tests appfab)

appfab_add_test(lens_cli_tests SOURCES lens/lens_cli_test.cpp LIBS appfab_test_support nlohmann_json::nlohmann_json)
add_dependencies(lens_cli_tests appfab)

appfab_add_test(capture_cli_tests SOURCES capture_cli/capture_cli_test.cpp LIBS appfab_test_support nlohmann_json::nlohmann_json)
add_dependencies(capture_cli_tests appfab appfab_fw_sim)

# ρ at the measurement's refractive index through measure --virtual, fit material and optics rho.
appfab_add_test(eta_cli_tests SOURCES eta/eta_cli_test.cpp
  LIBS appfab_test_support appfab::calibration appfab::camera appfab::optics appfab::io nlohmann_json::nlohmann_json)
add_dependencies(eta_cli_tests appfab appfab_fw_sim)

# Bad inputs, organised by class: a table of hostile files against every JSON reader.
appfab_add_test(bad_input_tests SOURCES bad_inputs/json_readers_test.cpp
  LIBS appfab::io appfab::fit appfab::recipe appfab::calibration appfab::capture appfab::camera appfab::device
       appfab::optics appfab::lens appfab::cam appfab_test_support)
appfab_add_test(bad_input_cli_tests SOURCES bad_inputs/cli_inputs_test.cpp
  LIBS appfab::fit appfab::recipe appfab_test_support)
add_dependencies(bad_input_cli_tests appfab)

# One lens through the CAM's three inputs (lens.json, EXR height map, STL): plan and verify each.
appfab_add_test(cam_routes_cli_tests SOURCES cam/cam_routes_cli_test.cpp
  LIBS appfab_test_support nlohmann_json::nlohmann_json LABELS cam)
add_dependencies(cam_routes_cli_tests appfab)
target_compile_definitions(cam_routes_cli_tests PRIVATE APPFAB_TEST_DATA_DIR="${APPFAB_DATA_DIR}")

add_subdirectory(fuzz)

# Hostile numbers per command family (exit codes, messages naming the option; docs/conventions.md).
appfab_add_test(bad_numbers_cli_tests SOURCES cli/bad_numbers_cli_test.cpp
  LIBS appfab_test_support nlohmann_json::nlohmann_json)
add_dependencies(bad_numbers_cli_tests appfab)
target_compile_definitions(bad_numbers_cli_tests PRIVATE APPFAB_TEST_DATA_DIR="${APPFAB_DATA_DIR}")

# appfab recipe --perceptual (spec §3.10): both distances, ΔE00 under three illuminants, bad options.
appfab_add_test(perceptual_cli_tests SOURCES perceptual/perceptual_cli_test.cpp
  LIBS appfab_test_support appfab::io nlohmann_json::nlohmann_json)
add_dependencies(perceptual_cli_tests appfab)
