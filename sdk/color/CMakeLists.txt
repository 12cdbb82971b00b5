appfab_add_library(color
  SOURCES spectrum.cpp cie.cpp colorimetry.cpp adaptation.cpp srgb.cpp difference.cpp band_responses.cpp
          reconstruction.cpp reflectance_sets.cpp band_colorimeter.cpp
  PUBLIC_LIBS appfab::core appfab::io Eigen3::Eigen)
target_compile_definitions(appfab_color PRIVATE _USE_MATH_DEFINES)

appfab_add_test(color_tests
  SOURCES tests/spectrum_test.cpp tests/colorimetry_test.cpp tests/difference_test.cpp tests/reconstruction_test.cpp
  LIBS appfab::color)
if(TARGET color_tests)
  target_compile_definitions(color_tests PRIVATE APPFAB_COLOR_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/tests/data"
                                                 _USE_MATH_DEFINES)
endif()

# Reconstruction accuracy report (docs/colour.md): mean/p95 ΔE00 per method on held-back and foreign spectra.
appfab_add_benchmark(bench_color_reconstruction SOURCES bench/reconstruction_report.cpp LIBS appfab::color)
