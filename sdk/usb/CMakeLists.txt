# USB transports: usb: (libusb-1.0, vendor bulk interface) and hid: (hidapi over hidraw).
pkg_check_modules(HIDAPI_HIDRAW QUIET IMPORTED_TARGET hidapi-hidraw)
appfab_require(HIDAPI_HIDRAW_FOUND "hidapi (hidraw backend)" libhidapi-dev)
appfab_add_library(usb
  SOURCES common.cpp libusb_transport.cpp hid_transport.cpp
  PUBLIC_LIBS appfab::core
  PRIVATE_LIBS appfab::fwusb PkgConfig::LIBUSB PkgConfig::HIDAPI_HIDRAW)
target_link_libraries(appfab_usb PUBLIC appfab::fwusb)

# usb: and hid: as appfab::device transports (Device::open("usb:...")).
appfab_add_library(usb_link SOURCES device_link.cpp PUBLIC_LIBS appfab::usb appfab::device)

appfab_add_test(usb_tests SOURCES tests/transport_test.cpp tests/device_link_test.cpp LIBS appfab::usb_link)
if(TARGET usb_tests)
  target_compile_definitions(usb_tests PRIVATE APPFAB_TEST_DATA_DIR="${APPFAB_DATA_DIR}")
endif()

# The SDK test suite that runs inside the virtual USB lab against the linux-gadget board
# (hil/vlab/scenarios); outside the lab it needs a device and is not registered with CTest.
# A GoogleTest program: built with the test suites only (APPFAB_BUILD_TESTS).
if(APPFAB_BUILD_TESTS)
  add_executable(usb_vlab_tests tests/vlab_device_test.cpp tests/vlab_firmware_test.cpp)
  appfab_target_defaults(usb_vlab_tests)
  target_link_libraries(usb_vlab_tests PRIVATE appfab::usb_link PkgConfig::LIBUSB GTest::gtest)
endif()

# Latency/throughput bench command for a live link (the lab runs it; see hil/vlab).
add_executable(bench_usb_link bench/bench_usb_link.cpp)
appfab_target_defaults(bench_usb_link)
target_link_libraries(bench_usb_link PRIVATE appfab::usb appfab::io)
