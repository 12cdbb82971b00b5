# appfab_target_defaults(<target>): warnings as errors and sanitizers for the project's own code.
# Third-party headers come in as SYSTEM includes (find_package imported targets), so -Werror
# applies to our code only.
function(appfab_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wpedantic -Wshadow
                                           -Wnon-virtual-dtor -Wno-missing-field-initializers)
  if(APPFAB_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# appfab_add_test(<name> SOURCES ... LIBS ... [LABELS ...]): one GoogleTest executable in bin/,
# registered with CTest test by test.
function(appfab_add_test name)
  if(NOT APPFAB_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  appfab_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  # Build time: a test file's cost is mostly its headers (GoogleTest, JSON, Eigen), so a test
  # executable's files are compiled in unity batches (their helpers must not clash by name).
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}"
    DISCOVERY_TIMEOUT 60)
endfunction()

# appfab_add_benchmark(<name> SOURCES ... LIBS ...): a Google Benchmark program in bin/.
function(appfab_add_benchmark name)
  if(NOT APPFAB_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  appfab_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark)
endfunction()
