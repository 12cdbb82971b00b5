# Steganographic lens design (spec ch. 4): matching, orientation, annealing, heights, simulator.
appfab_add_library(lens
  SOURCES setup.cpp optics.cpp matching.cpp anneal.cpp heights.cpp surface.cpp simulate.cpp design.cpp
          variants.cpp
          example.cpp
          universal.cpp texture.cpp rough.cpp mill_mode.cpp
  INCLUDE_DIR ${APPFAB_GEOMETRY_INCLUDE_DIR}
  PUBLIC_LIBS appfab::core appfab::io Eigen3::Eigen
  PRIVATE_LIBS nlohmann_json::nlohmann_json)

appfab_add_test(lens_tests
  SOURCES tests/optics_test.cpp tests/matching_test.cpp tests/anneal_test.cpp tests/heights_test.cpp
          tests/simulate_test.cpp tests/design_test.cpp tests/variants_test.cpp
          tests/universal_test.cpp tests/rough_test.cpp tests/mill_mode_test.cpp
  LIBS appfab::lens)
if(TARGET lens_tests)
  target_link_libraries(lens_tests PRIVATE appfab_test_support)
endif()

appfab_add_benchmark(bench_lens SOURCES bench/bench_lens.cpp LIBS appfab::lens appfab::mesh)

# matching.cpp: the eq. 4.1 score loop (score_row) selects between computed values; GCC vectorises
# that only when FP operations may be evaluated speculatively. -fno-trapping-math allows it and
# changes no value (no contraction or reassociation: only FP exception flags are no longer kept).
set_source_files_properties(matching.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
