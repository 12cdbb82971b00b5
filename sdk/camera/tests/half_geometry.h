// Test support: the reference bench at half resolution (400×300 px, 0.1 mm pixels), so that
// end-to-end tests stay fast under ASan. Shared by the capture and calibration tests.
#pragma once

#include "appfab/camera/device_geometry.h"

namespace appfab::camera::testing {

inline DeviceGeometry half_resolution_geometry() {
  DeviceGeometry g = default_device_geometry();
  g.name = "test bench (half resolution)";
  g.width_px = 400;
  g.height_px = 300;
  g.pixel_pitch_mm = 0.1;
  g.reflectance_roi = {225, 100, 100, 100};
  g.patches[0].roi = {10, 10, 20, 20};
  g.patches[1].roi = {370, 10, 20, 20};
  g.patches[2].roi = {10, 270, 20, 20};
  g.patches[3].roi = {370, 270, 20, 20};
  g.profile_x_start_px = 10;
  g.profile_x_end_px = 200;
  for (int b = 0; b < 5; ++b) g.fibres[b].row_px = 75 + 37 * b;
  g.validate();
  return g;
}

}  // namespace appfab::camera::testing
