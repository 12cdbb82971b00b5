# Fuzz targets for the host readers (fuzz_readers.cpp): measurement/database, calibration, program,
# lens.json, machine profile, the verifier's G-code/RML-1 parsers, spectrum CSV tables and STL/OBJ meshes. Each is one executable,
# bin/fuzz_<name>, and a bounded CTest run over the corpus shipped in corpus/<name>/ (new inputs go to
# the build tree's fuzz_corpus/<name>/).
#   GCC with clang's libFuzzer runtime installed (Debian libclang-rt-14-dev): libFuzzer, with the
#     reader's own source compiled into the target with GCC's -fsanitize-coverage=trace-pc,trace-cmp
#     (coverage_bridge.cpp turns it into libFuzzer counters) and ASan + UBSan.
#   Clang as the project compiler: -fsanitize=fuzzer,address,undefined.
#   Neither: plain_driver.cpp, which runs the corpus and seeded mutations of it (no coverage).
set(APPFAB_FUZZ_RUNS 2000 CACHE STRING "Inputs per fuzz target in the bounded CTest run")
file(GLOB _appfab_libfuzzer /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a)
set(_mode plain)
if(NOT APPFAB_SANITIZE)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    set(_mode clang)
  elseif(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND _appfab_libfuzzer)
    list(GET _appfab_libfuzzer 0 APPFAB_LIBFUZZER)
    set(_mode gcc_libfuzzer)
  endif()
endif()
message(STATUS "appfab fuzz targets: ${_mode}")

# name | define | library | the reader's source (compiled into the target for coverage)
set(_targets
    "measurement|MEASUREMENT|appfab::io|sdk/io/measurement.cpp"
    "calibration|CALIBRATION|appfab::calibration|sdk/calibration/calibration.cpp"
    "program|PROGRAM|appfab::device|sdk/device/program_json.cpp"
    "lens|LENS|appfab::lens|geometry/lens/design.cpp"
    "machine|MACHINE|appfab::cam|geometry/cam/machine.cpp"
    "toolpath|TOOLPATH|appfab::cam|geometry/cam/parse_toolpath.cpp"
    "spectrum|SPECTRUM|appfab::color|sdk/color/spectrum.cpp"
    "mesh|MESH|appfab::mesh|geometry/mesh/read.cpp")
add_test(NAME fuzz_readers_corpus_dir COMMAND ${CMAKE_COMMAND} -E make_directory
         ${CMAKE_BINARY_DIR}/fuzz_corpus/measurement ${CMAKE_BINARY_DIR}/fuzz_corpus/calibration
         ${CMAKE_BINARY_DIR}/fuzz_corpus/program ${CMAKE_BINARY_DIR}/fuzz_corpus/lens
         ${CMAKE_BINARY_DIR}/fuzz_corpus/machine ${CMAKE_BINARY_DIR}/fuzz_corpus/toolpath
         ${CMAKE_BINARY_DIR}/fuzz_corpus/spectrum ${CMAKE_BINARY_DIR}/fuzz_corpus/mesh)
set_tests_properties(fuzz_readers_corpus_dir PROPERTIES FIXTURES_SETUP fuzz_readers_corpus)
foreach(entry IN LISTS _targets)
  string(REPLACE "|" ";" f "${entry}")
  list(GET f 0 name)
  list(GET f 1 define)
  list(GET f 2 lib)
  list(GET f 3 reader)
  set(t fuzz_${name})
  add_executable(${t} fuzz_readers.cpp)
  appfab_target_defaults(${t})
  target_compile_definitions(${t} PRIVATE APPFAB_FUZZ_${define})
  target_link_libraries(${t} PRIVATE ${lib})
  if(_mode STREQUAL "gcc_libfuzzer")
    target_sources(${t} PRIVATE coverage_bridge.cpp ${PROJECT_SOURCE_DIR}/${reader})
    set_source_files_properties(${PROJECT_SOURCE_DIR}/${reader} fuzz_readers.cpp
                                PROPERTIES COMPILE_OPTIONS "-fsanitize-coverage=trace-pc,trace-cmp")
    target_compile_options(${t} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                        -fno-sanitize-recover=undefined)
    target_link_options(${t} PRIVATE -fsanitize=address,undefined -Wl,--allow-multiple-definition)
    target_link_libraries(${t} PRIVATE ${APPFAB_LIBFUZZER} pthread)
  elseif(_mode STREQUAL "clang")
    target_sources(${t} PRIVATE ${PROJECT_SOURCE_DIR}/${reader})
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
    target_link_options(${t} PRIVATE -fsanitize=fuzzer,address,undefined -Wl,--allow-multiple-definition)
  else()
    target_sources(${t} PRIVATE plain_driver.cpp)
  endif()
  add_test(NAME ${t}
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
                   $<TARGET_FILE:${t}> -runs=${APPFAB_FUZZ_RUNS} -seed=1 -max_len=8192 -rss_limit_mb=1024
                   -timeout=60 ${CMAKE_BINARY_DIR}/fuzz_corpus/${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(${t} PROPERTIES LABELS "fuzz" TIMEOUT 300 FIXTURES_REQUIRED fuzz_readers_corpus
                                       WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()
