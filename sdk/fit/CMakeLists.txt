appfab_add_library(fit
  SOURCES forward.cpp pigments.cpp single.cpp global.cpp mixture.cpp synthetic.cpp validation.cpp
  PUBLIC_LIBS appfab::core appfab::io appfab::optics Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json)

appfab_add_test(fit_tests
  SOURCES tests/pigments_test.cpp tests/single_test.cpp tests/mixture_test.cpp tests/synthetic_test.cpp tests/e2e_test.cpp
  LIBS appfab::fit)

# ρ at the measurement's refractive index (optics::RhoTable::for_eta through the fitters).
appfab_add_test(fit_eta_tests SOURCES tests/eta_test.cpp LIBS appfab::fit)

appfab_add_benchmark(bench_fit SOURCES bench/fit_bench.cpp LIBS appfab::fit)

# Concentration, weight and size limits of the fitters' inputs.
if(TARGET fit_tests)
  target_sources(fit_tests PRIVATE tests/limits_test.cpp)
  target_link_libraries(fit_tests PRIVATE appfab_test_support)
endif()

# A reduced §3.9.1 study with tolerances (the full one: appfab bench validate, docs/fit_validation.md).
appfab_add_test(fit_study_tests SOURCES tests/study_test.cpp LIBS appfab::fit)
