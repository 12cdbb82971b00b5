# The appearance editor's numerical core (spec §3.7.2–3.7.3; sdk/editor/README.md, docs/editor.md).
appfab_add_library(editor
  SOURCES colour_variations.cpp translucency.cpp gamut.cpp shadow_edge.cpp history.cpp editor.cpp
  PUBLIC_LIBS appfab::core appfab::io appfab::color appfab::optics appfab::fit appfab::recipe
              Eigen3::Eigen nlohmann_json::nlohmann_json)

appfab_add_test(editor_tests
  SOURCES tests/variations_test.cpp tests/shadow_edge_test.cpp tests/history_test.cpp tests/editor_test.cpp
  LIBS appfab::editor)

# All twelve variations with their 256² previews (docs/editor.md).
appfab_add_benchmark(bench_editor SOURCES bench/editor_bench.cpp LIBS appfab::editor)
