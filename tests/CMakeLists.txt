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

appfab_add_test(device_list_cli_tests SOURCES cli/device_list_cli_test.cpp
  LIBS appfab_test_support nlohmann_json::nlohmann_json)
add_dependencies(device_list_cli_tests appfab)

appfab_add_test(lens_cli_tests SOURCES lens/lens_cli_test.cpp LIBS appfab_test_support nlohmann_json::nlohmann_json)
add_dependencies(lens_cli_tests appfab)

appfab_add_test(capture_cli_tests SOURCES capture_cli/capture_cli_test.cpp LIBS appfab_test_support nlohmann_json::nlohmann_json)
add_dependencies(capture_cli_tests appfab appfab_fw_sim)

# Hostile numbers per command family (exit codes, messages naming the option; docs/conventions.md).
appfab_add_test(bad_numbers_cli_tests SOURCES cli/bad_numbers_cli_test.cpp
  LIBS appfab_test_support nlohmann_json::nlohmann_json)
add_dependencies(bad_numbers_cli_tests appfab)
target_compile_definitions(bad_numbers_cli_tests PRIVATE APPFAB_TEST_DATA_DIR="${APPFAB_DATA_DIR}")
