appfab_add_library(optics
  SOURCES gauss_legendre.cpp fresnel.cpp fit_range.cpp qd.cpp mc.cpp rte_slab.cpp rho_table.cpp validation.cpp
  PUBLIC_LIBS appfab::core appfab::io Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json)

appfab_add_test(optics_tests
  SOURCES tests/fresnel_test.cpp tests/fit_range_test.cpp tests/qd_test.cpp tests/mc_test.cpp tests/rte_test.cpp tests/rho_table_test.cpp
  LIBS appfab::optics appfab::io)

appfab_add_benchmark(bench_optics SOURCES bench/bench_optics.cpp LIBS appfab::optics)

# Photon-count and extinction limits (docs/conventions.md, "Work limits").
if(TARGET optics_tests)
  target_sources(optics_tests PRIVATE tests/limits_test.cpp)
  target_link_libraries(optics_tests PRIVATE appfab_test_support)
endif()
