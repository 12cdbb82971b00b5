# The `appfab editor` web server (spec §3.7.2–3.7.3, docs/editor.md): the page in web/, embedded
# into the library at build time (cmake/embed_files.cmake), served by cpp-httplib in front of the
# editing session of sdk/editor.
pkg_check_modules(CPPHTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
appfab_require(CPPHTTPLIB_FOUND "cpp-httplib" libcpp-httplib-dev)

# The page's files, in the order they are embedded.
set(APPFAB_EDITOR_WEB_FILES index.html editor.css editor.js)
set(web_sources ${APPFAB_EDITOR_WEB_FILES})
list(TRANSFORM web_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/web/)
set(web_cpp ${CMAKE_CURRENT_BINARY_DIR}/web_files.cpp)
add_custom_command(
  OUTPUT ${web_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${web_cpp} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/web
          "-DFILES=${APPFAB_EDITOR_WEB_FILES}" -DNAMESPACE=appfab::editor_server
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${web_sources} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the editor's page (host_tools/editor/web)"
  VERBATIM)

add_library(appfab_editor_server STATIC server.cpp session.cpp embedded_files.cpp ${web_cpp})
add_library(appfab::editor_server ALIAS appfab_editor_server)
target_include_directories(appfab_editor_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# cpp-httplib's Debian build is split (declarations in the header, code in libcpp-httplib.so): its
# pkg-config Cflags (OpenSSL/zlib/Brotli support) must be used or the class layouts differ from the .so.
target_link_libraries(appfab_editor_server PUBLIC appfab::core appfab::io appfab::editor appfab::fit appfab::recipe nlohmann_json::nlohmann_json
                                           PRIVATE PkgConfig::CPPHTTPLIB Threads::Threads)
appfab_target_defaults(appfab_editor_server)
# GCC 12 at -O1 with the sanitizers warns "may be used uninitialized" inside libstdc++'s <regex>
# (std::function in its NFA states, instantiated in this target's route patterns): a false positive
# in the standard library's code, silenced for this target only.
if(APPFAB_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(appfab_editor_server PRIVATE -Wno-maybe-uninitialized)
endif()

appfab_add_test(editor_server_tests SOURCES tests/server_test.cpp
  LIBS appfab::editor_server appfab_test_support PkgConfig::CPPHTTPLIB LABELS editor)
if(TARGET editor_server_tests)
  target_compile_definitions(editor_server_tests PRIVATE APPFAB_EDITOR_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")
endif()
