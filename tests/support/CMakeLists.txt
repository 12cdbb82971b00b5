# Test helpers shared by the module unit tests (<module>/tests/) and the cross-module tests (tests/):
# the message and code of the appfab::Error a call throws (error_of.h), scratch folders
# (temp_dir.h), and running a program to capture its exit status and output (run_command.h).
# Configured before the modules so that their tests link it without depending on anything in tests/.
add_library(appfab_test_support STATIC run_command.cpp)
target_include_directories(appfab_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(appfab_test_support PUBLIC appfab_core GTest::gtest)
appfab_target_defaults(appfab_test_support)
target_compile_definitions(appfab_test_support PRIVATE APPFAB_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
