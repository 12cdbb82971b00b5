# Device control: transports (sim, unix, serial, qemu; usb/hid register themselves), Device, the
# clock model, programs as JSON. Compiles the firmware's protocol codec (appfab_protocol) in.
appfab_add_library(device
  SOURCES transport.cpp device.cpp program_json.cpp timing_plot.cpp
  PUBLIC_LIBS appfab::core appfab::io appfab::protocol nlohmann_json::nlohmann_json)
target_compile_definitions(appfab_device PRIVATE
  APPFAB_BUILD_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  APPFAB_FW_MPS2_IMAGE="${CMAKE_BINARY_DIR}/firmware/mps2-an386/appfab_fw_mps2.elf")

appfab_add_test(device_tests
  SOURCES tests/clock_model_test.cpp tests/program_json_test.cpp tests/device_sim_test.cpp tests/serial_pty_test.cpp
  LIBS appfab::device appfab_fw_core util appfab_test_support
  LABELS device)
if(TARGET device_tests)
  add_dependencies(device_tests appfab_fw_sim)
  target_include_directories(device_tests PRIVATE ${APPFAB_FW_CORE_DIR}/tests)
endif()

appfab_add_benchmark(bench_device_ping SOURCES bench/ping_bench.cpp LIBS appfab::device)
if(TARGET bench_device_ping)
  add_dependencies(bench_device_ping appfab_fw_sim)
endif()
