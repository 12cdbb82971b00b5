# The perceptual appearance distance and perceptual recipes (spec §3.10, eq. 3.18–3.20).
appfab_add_library(perceptual
  SOURCES distance.cpp recipe.cpp colour_space.cpp study.cpp
  PUBLIC_LIBS appfab::fit appfab::color appfab::recipe Ceres::ceres)

# The Monte Carlo cases (synthetic targets, the study end to end) take tens of seconds in release on
# a loaded machine, several times that under ASan.
appfab_add_test(perceptual_tests SOURCES tests/distance_test.cpp tests/colour_space_test.cpp tests/study_test.cpp
  LIBS appfab::perceptual TIMEOUT 600)

appfab_add_benchmark(bench_perceptual SOURCES bench/perceptual_bench.cpp LIBS appfab::perceptual)
