// Synthetic design surfaces with known geometry for the cam tests.
#pragma once

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "appfab/cam/toolpath.h"
#include "appfab/io/heightmap.h"

namespace appfab::cam::testing {

inline HeightMap flat_surface(double w_mm, double p, float z) {
  const int n = static_cast<int>(std::lround(w_mm / p));
  return HeightMap(n, n, p, 0, 0, z);
}

// A mesa: base at z0, a plateau z0 + h in the middle, walls of `wall_deg` from horizontal.
inline HeightMap mesa_surface(double w_mm, double p, double z0, double h, double wall_deg,
                              double plateau_mm) {
  const int n = static_cast<int>(std::lround(w_mm / p));
  HeightMap m(n, n, p, 0, 0);
  const double c = 0.5 * w_mm, slope = std::tan(wall_deg * 3.14159265358979323846 / 180);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double d = std::max(std::abs(m.x_mm(i) - c), std::abs(m.y_mm(j) - c)) - 0.5 * plateau_mm;
      m.at(i, j) = static_cast<float>(z0 + std::clamp(h - d * slope, 0.0, h));
    }
  return m;
}

// A spherical cap of radius Rs on a base plane z0, centred in the map.
inline HeightMap cap_surface(double w_mm, double p, double z0, double Rs, double cap_h) {
  const int n = static_cast<int>(std::lround(w_mm / p));
  HeightMap m(n, n, p, 0, 0);
  const double c = 0.5 * w_mm;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double r2 = std::pow(m.x_mm(i) - c, 2) + std::pow(m.y_mm(j) - c, 2);
      m.at(i, j) =
          static_cast<float>(z0 + std::max(0.0, std::sqrt(std::max(0.0, Rs * Rs - r2)) - (Rs - cap_h)));
    }
  return m;
}

// Vertical walls facing every direction on a floor z0 (an 8 mm square map): a round boss (radius
// 1.5 mm, centred at (2.3, 2.3)) and a 2.8 x 1.2 mm block turned 30 degrees (centred at (5.6, 5.6)),
// both z0 + h high.
inline HeightMap towers_surface(double p, double z0, double h) {
  const int n = static_cast<int>(std::lround(8.0 / p));
  HeightMap m(n, n, p, 0, 0, static_cast<float>(z0));
  const double c = std::cos(3.14159265358979323846 / 6), s = std::sin(3.14159265358979323846 / 6);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = m.x_mm(i), y = m.y_mm(j);
      const double u = c * (x - 5.6) + s * (y - 5.6), v = -s * (x - 5.6) + c * (y - 5.6);
      if (std::hypot(x - 2.3, y - 2.3) <= 1.5 || (std::abs(u) <= 1.4 && std::abs(v) <= 0.6))
        m.at(i, j) = static_cast<float>(z0 + h);
    }
  return m;
}

// Roughing with `rough` (a flat end mill), then finishing with `tool`, on a square stock.
inline PlanOptions rough_finish_options(const std::string& tool, const std::string& rough, double stepover_mm,
                                        double stock_xy_mm, double stock_z_mm, double output_step_mm) {
  PlanOptions o;
  o.tool = parse_tool(tool);
  o.rough = true;
  o.rough_tool = parse_tool(rough);
  o.stepover_mm = stepover_mm;
  o.stock.x_mm = o.stock.y_mm = stock_xy_mm;
  o.stock.z_mm = stock_z_mm;
  o.output_step_mm = output_step_mm;
  return o;
}

inline std::string temp_dir(const std::string& name) {
  const auto d =
      std::filesystem::temp_directory_path() / ("appfab_cam_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

}  // namespace appfab::cam::testing
