appfab_add_library(io
  SOURCES atomic_file.cpp input_limits.cpp json_file.cpp json_fields.cpp png.cpp plot.cpp exr.cpp heightmap.cpp measurement.cpp
  PUBLIC_LIBS appfab::core nlohmann_json::nlohmann_json
  PRIVATE_LIBS PNG::PNG OpenEXR::OpenEXR)

appfab_add_test(io_tests
  SOURCES tests/png_test.cpp tests/plot_test.cpp tests/atomic_file_test.cpp tests/exr_test.cpp
          tests/measurement_test.cpp tests/json_fields_test.cpp tests/input_limits_test.cpp tests/image_limits_test.cpp
  LIBS appfab::io appfab_test_support OpenEXR::OpenEXR)

# XML text escaping shared by the SVG plots and the scene export (io/xml_text.h).
target_sources(appfab_io PRIVATE xml_text.cpp)
