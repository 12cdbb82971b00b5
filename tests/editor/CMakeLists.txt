# The appearance editor in a real browser (editor.test.mjs): Debian's chromium driven by
# playwright-core (package.json + package-lock.json here; scripts/setup runs `npm ci`) against the
# real `appfab editor`. A missing Node, playwright-core or Chromium fails the test with what to
# install; nothing is skipped. The screenshot lands in this folder of the build tree (editor.png).
find_program(APPFAB_NODE node)
if(APPFAB_NODE)
  add_test(NAME editor_browser COMMAND ${APPFAB_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/editor.test.mjs)
else()
  add_test(NAME editor_browser COMMAND sh -c
           "echo 'editor_browser: Node (>= 20) not found: install nodejs and npm, then run scripts/setup' >&2; exit 1")
endif()
set_tests_properties(editor_browser PROPERTIES
  ENVIRONMENT "APPFAB_BIN=$<TARGET_FILE:appfab>;APPFAB_EDITOR_ARTEFACTS=${CMAKE_CURRENT_BINARY_DIR}"
  TIMEOUT 600 LABELS "editor;browser")

# `appfab editor` refusing to start (exit codes and messages).
appfab_add_test(editor_cli_tests SOURCES editor_cli_test.cpp LIBS appfab::fit appfab_test_support LABELS editor)
add_dependencies(editor_cli_tests appfab)
