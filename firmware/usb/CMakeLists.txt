# The USB device layer (freestanding C++17, no heap): descriptors, control requests, frame pipes.
# Compiled for the boards (production STM32F4, linux-gadget) and into the SDK (framing, descriptors).
add_library(appfab_fwusb STATIC descriptors.cpp framing.cpp device.cpp)
add_library(appfab::fwusb ALIAS appfab_fwusb)
target_include_directories(appfab_fwusb PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_target_properties(appfab_fwusb PROPERTIES CXX_STANDARD 17)
target_compile_options(appfab_fwusb PRIVATE -fno-exceptions -fno-rtti)
appfab_target_defaults(appfab_fwusb)
if(APPFAB_SANITIZE)
  target_link_options(appfab_fwusb INTERFACE -fsanitize=address,undefined)
endif()

appfab_add_test(fwusb_tests SOURCES tests/framing_test.cpp tests/device_test.cpp LIBS appfab::fwusb)

# Boards that need the USB device layer (added from here, so firmware/boards/ lists only the core's boards).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../boards/linux-gadget/CMakeLists.txt)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../boards/linux-gadget ${CMAKE_CURRENT_BINARY_DIR}/linux-gadget)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../boards/stm32f411/CMakeLists.txt)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../boards/stm32f411 ${CMAKE_CURRENT_BINARY_DIR}/stm32f411)
endif()
