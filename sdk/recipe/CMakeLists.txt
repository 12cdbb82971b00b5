appfab_add_library(recipe
  SOURCES recipe.cpp dilution.cpp color.cpp compare.cpp lab_database.cpp
  PUBLIC_LIBS appfab::core appfab::io appfab::color appfab::fit nlohmann_json::nlohmann_json)

appfab_add_test(recipe_tests SOURCES tests/recipe_test.cpp tests/dilution_test.cpp tests/color_test.cpp
  tests/lab_database_test.cpp LIBS appfab::recipe)

# Weight limits of the dilution plan (docs/conventions.md, "Work limits").
if(TARGET recipe_tests)
  target_sources(recipe_tests PRIVATE tests/limits_test.cpp)
  target_link_libraries(recipe_tests PRIVATE appfab_test_support)
endif()

# The colour of one recipe, P_Lab(c, d) (§3.7.1; docs/colour.md).
appfab_add_benchmark(bench_recipe_color SOURCES bench/color_bench.cpp LIBS appfab::recipe)

# The lab loop's compare and database design (recipe/compare.h, recipe/lab_database.h).
appfab_add_benchmark(bench_lab SOURCES bench/lab_bench.cpp LIBS appfab::recipe)
if(TARGET bench_lab)
  target_compile_definitions(bench_lab PRIVATE APPFAB_BENCH_DATA_DIR="${APPFAB_DATA_DIR}")
endif()
