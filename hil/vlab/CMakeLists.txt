# The virtual USB lab: a Debian kernel with dummy_hcd, FunctionFS, usb_f_hid and vivid under QEMU
# (see README.md). The programs run inside are built here; the lab runs as one CTest test in the
# release suite. It is not registered in the sanitizer build (the guest has no ASan runtime set-up).
add_executable(vlab_exit guest/vlab_exit.cpp)
appfab_target_defaults(vlab_exit)

# The HIL runner gets the usb: and hid: schemes (its usb rig then runs the firmware scenarios
# over both interfaces in the lab: scenarios/60-hil_usb.sh).
if(TARGET appfab_hil)
  target_sources(appfab_hil PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/register_usb.cpp)
  target_link_libraries(appfab_hil PRIVATE appfab::usb_link)
endif()

# The V4L2 camera against vivid's output->capture loopback (scenarios/70-vivid_loopback.sh).
if(TARGET appfab::capture)
  add_executable(vivid_loopback vivid_loopback.cpp)
  appfab_target_defaults(vivid_loopback)
  target_link_libraries(vivid_loopback PRIVATE appfab::capture appfab::camera)
  list(APPEND APPFAB_VLAB_EXTRA_TARGETS vivid_loopback)
endif()

# Targets whose executables the lab copies into the guest (names listed in programs.txt).
set(APPFAB_VLAB_TARGETS vlab_exit ${APPFAB_VLAB_EXTRA_TARGETS})
foreach(t appfab appfab_hil appfab_gadget usb_vlab_tests bench_usb_link)
  if(TARGET ${t})
    list(APPEND APPFAB_VLAB_TARGETS ${t})
  endif()
endforeach()
add_custom_target(vlab_programs DEPENDS ${APPFAB_VLAB_TARGETS})

# The limits are hang guards, not expectations: each scenario has its own (`# timeout:`), and the
# whole run took 3.4-4.8 min of CTest time with the host's load average at 16-23, up to 6.5 min
# with one more core kept busy (README.md); the VM is killed after 15 min, CTest after 20.
if(APPFAB_BUILD_TESTS AND NOT APPFAB_SANITIZE)
  add_test(NAME vlab
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vlab.sh --bin ${CMAKE_BINARY_DIR}/bin --work ${CMAKE_BINARY_DIR}/vlab
            --timeout 900)
  set_tests_properties(vlab PROPERTIES TIMEOUT 1200 LABELS "hil;vlab" RUN_SERIAL TRUE)
endif()
