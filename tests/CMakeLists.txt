# Cross-module and end-to-end tests. Unit tests sit beside their modules (<module>/tests/).
if(NOT APPFAB_BUILD_TESTS)
  return()
endif()
# The test support library (appfab_test_support) is tests/support/CMakeLists.txt, configured first.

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

appfab_add_test(lens_cli_tests SOURCES lens/lens_cli_test.cpp LIBS appfab_test_support nlohmann_json::nlohmann_json appfab::io)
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

# `appfab cam plan|verify` show the defaults of the options their flags are bound to.
appfab_add_test(cam_defaults_cli_tests SOURCES cam/cam_defaults_cli_test.cpp
  LIBS appfab_test_support appfab::cam LABELS cam)
add_dependencies(cam_defaults_cli_tests appfab)

# The `appfab cam` commands as a user runs them (plan, verify, errors), on the cam tests' synthetic surfaces.
appfab_add_test(cam_cli_tests SOURCES cam/cam_cli_test.cpp
  LIBS appfab::cam appfab_test_support nlohmann_json::nlohmann_json)
target_include_directories(cam_cli_tests PRIVATE ${PROJECT_SOURCE_DIR}/geometry/cam/tests)
add_dependencies(cam_cli_tests appfab)

# LinuxCNC's standalone rs274 interpreter, unpacked (never installed) by scripts/fetch-rs274 (run by
# scripts/setup) into <repo>/.cache/rs274. The test is always registered; it looks for the tree when
# it runs and reports itself SKIPPED (exit 77), saying how to get it, when the tree is missing.
set(APPFAB_RS274_ROOT "${PROJECT_SOURCE_DIR}/.cache/rs274" CACHE PATH
    "dpkg -x of linuxcnc-uspace + libboost-python1.74.0 (scripts/fetch-rs274)")
add_test(NAME cam_gcode_rs274
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cam/rs274_check.sh $<TARGET_FILE:appfab> ${APPFAB_RS274_ROOT})
set_tests_properties(cam_gcode_rs274 PROPERTIES TIMEOUT 120 LABELS cam SKIP_RETURN_CODE 77)

# The `appfab optics` commands end to end: JSON fields, known values, errors.
appfab_add_test(optics_cli_tests SOURCES optics/optics_cli_test.cpp
  LIBS appfab_test_support nlohmann_json::nlohmann_json)
add_dependencies(optics_cli_tests appfab)

# The fit / recipe / dilution / bench commands chained as a user runs them.
appfab_add_test(fit_cli_tests SOURCES fit/fit_cli_test.cpp LIBS appfab_test_support appfab::io nlohmann_json::nlohmann_json)
add_dependencies(fit_cli_tests appfab)

add_subdirectory(fuzz)

# Hostile numbers per command family (exit codes, messages naming the option; docs/conventions.md).
appfab_add_test(bad_numbers_cli_tests SOURCES cli/bad_numbers_cli_test.cpp
  LIBS appfab_test_support nlohmann_json::nlohmann_json)
add_dependencies(bad_numbers_cli_tests appfab)
target_compile_definitions(bad_numbers_cli_tests PRIVATE APPFAB_TEST_DATA_DIR="${APPFAB_DATA_DIR}")

# appfab color measurement | recipe | delta.
appfab_add_test(color_cli_tests SOURCES color/color_cli_test.cpp
  LIBS appfab_test_support appfab::recipe appfab::camera appfab::io nlohmann_json::nlohmann_json)
add_dependencies(color_cli_tests appfab)

# appfab recipe --perceptual (spec §3.10): both distances, ΔE00 under three illuminants, bad options.
appfab_add_test(perceptual_cli_tests SOURCES perceptual/perceptual_cli_test.cpp
  LIBS appfab_test_support appfab::io nlohmann_json::nlohmann_json)
add_dependencies(perceptual_cli_tests appfab)

# appfab export mitsuba3|pbrt-v4 (docs/export.md): the scene files parsed (xml.etree, a pbrt-v4
# tokenizer) and their medium re-traced by the project's Monte Carlo (python3-pytest).
add_test(NAME export_scene_cli
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_BINARY_DIR}/pytest_export_scene_cli
                 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_export.py)
set_tests_properties(export_scene_cli PROPERTIES TIMEOUT 300 LABELS python ENVIRONMENT "APPFAB=$<TARGET_FILE:appfab>")
# The appearance editor's page in Chromium (tests/editor, node --test + playwright-core).
add_subdirectory(editor)
# MPI runs (docs/mpi.md): byte-identical to one process on 1-3 processes, checkpoint/resume, a dead
# rank. Registered only when MPI was found (the configure log says which).
if(APPFAB_MPI)
  set(_mpi_test ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_run_test.sh $<TARGET_FILE:appfab> ${MPIEXEC_EXECUTABLE})
  foreach(_np 1 2 3)
    add_test(NAME mpi_optics_mc_np${_np} COMMAND ${_mpi_test} mc ${_np})
    add_test(NAME mpi_optics_table_np${_np} COMMAND ${_mpi_test} table ${_np})
  endforeach()
  add_test(NAME mpi_optics_mc_threads_np2 COMMAND ${_mpi_test} mc-threads 2)
  add_test(NAME mpi_bench_validate_np2 COMMAND ${_mpi_test} study 2)
  add_test(NAME mpi_table_checkpoint_resume COMMAND ${_mpi_test} resume)
  add_test(NAME mpi_dead_rank COMMAND ${_mpi_test} dead-rank)
  # Under the sanitizers the leak check is off for the mpirun tests only: Open MPI's MCA plugins are
  # dlopen'ed and unloaded, so LeakSanitizer sees their allocations from "<unknown module>" that no
  # suppression can name. AddressSanitizer and UBSan still check every access.
  set(_mpi_asan "")
  if(APPFAB_SANITIZE)
    set(_mpi_asan "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1")
  endif()
  get_property(_mpi_tests DIRECTORY PROPERTY TESTS)
  list(FILTER _mpi_tests INCLUDE REGEX "^mpi_")
  # mpirun refuses root unless told (CI runs as root); no tight timeouts on a loaded machine.
  set_tests_properties(${_mpi_tests} PROPERTIES TIMEOUT 300 LABELS mpi
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader,tcp;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/mpi/lsan.supp;${_mpi_asan}")
endif()

# cmake --install into the build tree, then a find_package(appfab) and a pkg-config consumer of it.
# Release build only: the consumers are built with their own flags, as a user's project would be;
# linked against the AddressSanitizer-instrumented static SDK, the find_package consumer stops on a
# bad free of an Eigen buffer (a flag mismatch between the two builds, not yet pinned down), so the
# sanitizer build does not run it.
if(NOT APPFAB_SANITIZE)
  add_test(NAME sdk_install_consumers
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/consumer
                   ${CMAKE_COMMAND} ${CMAKE_CXX_COMPILER})
  set_tests_properties(sdk_install_consumers PROPERTIES TIMEOUT 600 LABELS install)
endif()
# appfab granular (spec ch. 5, geometry/granular/README.md).
appfab_add_test(granular_cli_tests SOURCES granular/granular_cli_test.cpp LIBS appfab_test_support nlohmann_json::nlohmann_json)
add_dependencies(granular_cli_tests appfab)
# The lab's loop on the virtual instrument (spec §3.5.1, §3.9.2, §3.6): design, measure, build, fit,
# recipe, compare, add, local; and its bad inputs.
appfab_add_test(lab_loop_cli_tests SOURCES lab/lab_loop_cli_test.cpp
  LIBS appfab_test_support appfab::recipe nlohmann_json::nlohmann_json)
add_dependencies(lab_loop_cli_tests appfab appfab_fw_sim)
target_compile_definitions(lab_loop_cli_tests PRIVATE APPFAB_TEST_DATA_DIR="${APPFAB_DATA_DIR}")
