# The perceptual appearance distance and perceptual recipes (spec §3.10, eq. 3.18–3.20).
appfab_add_library(perceptual
  SOURCES distance.cpp recipe.cpp
  PUBLIC_LIBS appfab::fit Ceres::ceres)

appfab_add_test(perceptual_tests SOURCES tests/distance_test.cpp LIBS appfab::perceptual)
