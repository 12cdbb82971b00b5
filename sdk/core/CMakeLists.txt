appfab_add_library(core
  SOURCES error.cpp progress.cpp paths.cpp bands.cpp blocks.cpp ${APPFAB_VERSION_CPP}
  PUBLIC_LIBS Threads::Threads)
add_dependencies(appfab_core appfab_version_gen)
target_compile_definitions(appfab_core PRIVATE APPFAB_SOURCE_DATA_DIR="${APPFAB_DATA_DIR}"
  APPFAB_INSTALL_DATA_DIR="${CMAKE_INSTALL_PREFIX}/share/appfab/data")

appfab_add_test(core_tests SOURCES tests/error_test.cpp tests/progress_test.cpp tests/blocks_test.cpp LIBS appfab::core)
