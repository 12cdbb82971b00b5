# Granular media (spec ch. 5): grain statistics, volumetric path tracing and the diffusion switch.
# Uses sdk/optics (random streams), geometry/mesh (closed-mesh checks) and CGAL's AABB tree (shape.cpp).
appfab_add_library(granular
  SOURCES phase.cpp shape.cpp diffusion.cpp vpt.cpp grain.cpp grain_file.cpp
  INCLUDE_DIR ${APPFAB_GEOMETRY_INCLUDE_DIR}
  PUBLIC_LIBS appfab::core appfab::io appfab::optics appfab::mesh
  PRIVATE_LIBS CGAL::CGAL)
find_package(Threads REQUIRED)
target_link_libraries(appfab_granular PRIVATE Threads::Threads)

appfab_add_test(granular_tests
  SOURCES tests/phase_test.cpp tests/vpt_test.cpp tests/diffusion_test.cpp tests/grain_test.cpp
  LIBS appfab::granular appfab::optics appfab_test_support)

appfab_add_benchmark(bench_granular SOURCES bench/bench_granular.cpp LIBS appfab::granular appfab::optics)
# The DA bias study (docs/granular.md): a plain program in bin/, run by hand.
if(APPFAB_BUILD_BENCHMARKS)
  add_executable(granular_da_study bench/da_study.cpp)
  appfab_target_defaults(granular_da_study)
  target_link_libraries(granular_da_study PRIVATE appfab::granular)
endif()
