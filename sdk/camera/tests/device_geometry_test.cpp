#include "appfab/camera/device_geometry.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <utility>
#include <vector>

#include "appfab/camera/camera.h"
#include "appfab/core/error.h"

#include "error_of.h"
#include "json_reader_cases.h"
#include "temp_dir.h"

namespace appfab::camera {
namespace {

using appfab::testing::error_of;

TEST(DeviceGeometry, DefaultLoadsAndPlacesTheFibreCentre0p9mmBeforeTheFirstVisibleLocation) {
  const DeviceGeometry g = default_device_geometry();
  EXPECT_EQ(g.band_count(), 5);
  EXPECT_EQ(g.width_px, 800);
  // The left edge of pixel x_start_px is 0.9 mm from the fibre centre (spec §3.4).
  EXPECT_NEAR(g.profile_x_start_px * g.pixel_pitch_mm - g.fibre_centre_x_mm(), 0.9, 1e-12);
  // Pixel centre of the first visible pixel: 0.9 mm + half a pixel.
  EXPECT_NEAR(g.profile_r_mm(g.profile_x_start_px), 0.9 + 0.5 * g.pixel_pitch_mm, 1e-12);
  EXPECT_NEAR(g.profile_r_mm(g.profile_x_start_px + 10), 0.9 + 10.5 * g.pixel_pitch_mm, 1e-12);
  EXPECT_EQ(g.fibre_for_band(2).row_px, 300);
  EXPECT_THROW(g.fibre_for_band(7), Error);
}

TEST(DeviceGeometry, RoundTripsAndHashesTheContent) {
  const DeviceGeometry g = default_device_geometry();
  const DeviceGeometry back = device_geometry_from_json(to_json(g), "roundtrip");
  EXPECT_EQ(back.hash(), g.hash());
  EXPECT_EQ(g.hash().size(), 16u);
  DeviceGeometry moved = g;
  moved.patches[1].roi.x += 1;
  EXPECT_NE(moved.hash(), g.hash());
}

TEST(DeviceGeometry, BadFilesAreNamedWithTheirField) {
  auto j = to_json(default_device_geometry());
  auto missing = j;
  missing["sensor"].erase("pixel_pitch_mm");
  EXPECT_NE(error_of([&] { device_geometry_from_json(missing, "g.json"); }).find("sensor.pixel_pitch_mm"),
            std::string::npos);
  auto outside = j;
  outside["reflectance"]["roi"]["x"] = 790;
  EXPECT_NE(error_of([&] { device_geometry_from_json(outside, "g.json"); }).find("reflectance.roi"),
            std::string::npos);
  auto newer = j;
  newer["version"] = 2;
  EXPECT_NE(error_of([&] { device_geometry_from_json(newer, "g.json"); }).find("version"), std::string::npos);
  auto fibres = j;
  fibres["profile"]["fibres"].erase(0);
  EXPECT_NE(error_of([&] { device_geometry_from_json(fibres, "g.json"); }).find("profile.fibres"),
            std::string::npos);
  EXPECT_NE(
      error_of([] { load_device_geometry("/nonexistent/geometry.json"); }).find("/nonexistent/geometry.json"),
      std::string::npos);
}

// The reader's messages name the file and the field (appfab/io/json_fields.h).
TEST(DeviceGeometry, ReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  const appfab::testing::TempDir dir("device_geometry_reader");
  appfab::testing::expect_reader_errors(
      {dir / "geometry.json", to_json(default_device_geometry()), "appfab.device_geometry", 1,
       "/sensor/pixel_pitch_mm", "/patches/2/reflectance"},
      [](const std::string& p) { load_device_geometry(p); });
  // And a number out of its range: the fibre row must lie on the sensor.
  auto j = to_json(default_device_geometry());
  j["profile"]["fibres"][1]["row_px"] = 601;
  EXPECT_EQ(error_of([&] { device_geometry_from_json(j, "g.json"); }),
            "'g.json': profile.fibres[1].row_px: 601: outside the sensor (rows 0..599)");
}

// Every frame of a run is sensor-sized: a 40000 x 40000 sensor (6.4 GB per 32-bit frame) is refused
// when the geometry is read, by the image limits of io/input_limits.h; so is a width past int.
TEST(DeviceGeometry, SensorSizeIsBoundedByTheImageLimits) {
  const nlohmann::json j = to_json(default_device_geometry());
  for (const auto& [w, h] :
       std::vector<std::pair<std::int64_t, std::int64_t>>{{40000, 40000}, {8193, 8192}}) {
    auto big = j;
    big["sensor"]["width_px"] = w;
    big["sensor"]["height_px"] = h;
    const std::string e = error_of([&] { device_geometry_from_json(big, "g.json"); });
    EXPECT_NE(e.find("'g.json': sensor.width_px/height_px: sensor: " + std::to_string(w) + " x " +
                     std::to_string(h) + " pixels"),
              std::string::npos)
        << e;
    EXPECT_NE(e.find("exceeds the limit"), std::string::npos) << e;
  }
  auto wrapped = j;
  wrapped["sensor"]["width_px"] = 4294968096LL;  // 2^32 + 800: wraps to 800 in an int
  const std::string e = error_of([&] { device_geometry_from_json(wrapped, "g.json"); });
  EXPECT_EQ(e, "'g.json': sensor.width_px: 4294968096: must be in [-2147483648, 2147483647]");
}

TEST(Frame, ValidationNamesMisSizedAndOutOfRangeFrames) {
  Frame f;
  f.pixels = Image16(4, 3, 1, 100);
  f.bit_depth = 12;
  f.exposure_us = 10;
  EXPECT_NO_THROW(validate_frame(f, 4, 3, "frame 7"));
  EXPECT_NE(
      error_of([&] { validate_frame(f, 5, 3, "frame 7"); }).find("frame 7: frame is 4x3x1, expected 5x3x1"),
      std::string::npos);
  f.pixels.at(1, 1) = 4096;
  EXPECT_NE(error_of([&] { validate_frame(f, 4, 3, "frame 7"); }).find("4096"), std::string::npos);
  f.pixels.at(1, 1) = 0;
  f.exposure_us = 0;
  EXPECT_NE(error_of([&] { validate_frame(f, 4, 3, "frame 7"); }).find("exposure_us"), std::string::npos);
  EXPECT_THROW(validate_frame(Frame{}, 4, 3, "empty"), Error);
}

}  // namespace
}  // namespace appfab::camera
