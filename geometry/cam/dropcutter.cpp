#include "appfab/cam/dropcutter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "appfab/core/error.h"

namespace appfab::cam {

namespace {
// A sample at the tool's radius counts as under the tool (the verifier's r <= R), also when rounding
// puts it a hair outside: samples up to R + 1 nm are taken (the profile clamps r to R).
double reach2(double R) { return (R + 1e-6) * (R + 1e-6); }
}  // namespace

DropCutter::DropCutter(const HeightMap& map, const Tool& tool, double floor_z_mm)
    : map_(map), tool_(tool), floor_(floor_z_mm) {
  map_.validate();
  tool_.validate();
  require(std::isfinite(floor_z_mm), "floor_z_mm", floor_z_mm, "must be finite");
  gx_.nu = map_.nx;
  gx_.nv = map_.ny;
  gx_.z = map_.z_mm;
  gy_.nu = map_.ny;
  gy_.nv = map_.nx;
  gy_.z.resize(gx_.z.size());
  for (int j = 0; j < map_.ny; ++j)
    for (int i = 0; i < map_.nx; ++i) gy_.z[static_cast<std::size_t>(i) * map_.ny + j] = map_.at(i, j);
}

double DropCutter::tip_at(double x_mm, double y_mm) const {
  const double R = tool_.radius_mm(), p = map_.pixel_mm;
  const int i_lo = static_cast<int>(std::floor((x_mm - R - map_.origin_x_mm) / p - 0.5)) - 1;
  const int i_hi = static_cast<int>(std::ceil((x_mm + R - map_.origin_x_mm) / p - 0.5)) + 1;
  const int j_lo = static_cast<int>(std::floor((y_mm - R - map_.origin_y_mm) / p - 0.5)) - 1;
  const int j_hi = static_cast<int>(std::ceil((y_mm + R - map_.origin_y_mm) / p - 0.5)) + 1;
  const Profile profile = tool_.profile();
  // Samples outside the map are the padding: flat at the floor level.
  double best = -std::numeric_limits<double>::infinity();
  for (int j = j_lo; j <= j_hi; ++j) {
    const double dy = map_.y_mm(j) - y_mm;
    for (int i = i_lo; i <= i_hi; ++i) {
      const double dx = map_.x_mm(i) - x_mm;
      const double r2 = dx * dx + dy * dy;
      if (r2 > reach2(R)) continue;
      const bool in = i >= 0 && j >= 0 && i < map_.nx && j < map_.ny;
      const double z = in ? static_cast<double>(map_.at(i, j)) : floor_;
      best = std::max(best, z - profile(std::sqrt(r2)));
    }
  }
  if (!std::isfinite(best)) best = floor_;  // a tool thinner than the sample spacing, between samples
  return best;
}

// One raster line along the grid's fast axis u at position v_mm on the slow axis: toolpoints at
// u = origin_u + (i + 0.5) p for i in [i0, i1]. For every kernel element (row r, column offset du)
// within the tool radius, out[i] = max(out[i], z(r, i + du) - profile(dist)) — a streaming
// max-plus over contiguous memory that the compiler vectorises.
std::vector<double> DropCutter::line(const Grid& g, double origin_v, double v_mm, int i0, int i1,
                                     double shift_mm) const {
  require(i1 >= i0, "line range", i1 - i0, "must be non-empty");
  require(std::abs(shift_mm) < map_.pixel_mm, "line shift_mm", shift_mm, "must be smaller than the pixel");
  const double R = tool_.radius_mm(), p = map_.pixel_mm;
  const int K = static_cast<int>(std::ceil(R / p)) + 1;
  const int L = i1 - i0 + 1;
  const float floor_f = static_cast<float>(floor_);
  std::vector<float> out(static_cast<std::size_t>(L), -std::numeric_limits<float>::infinity());
  std::vector<float> buf(static_cast<std::size_t>(L + 2 * K));
  const double vc = (v_mm - origin_v) / p - 0.5;  // continuous row index of the line
  const int r_lo = static_cast<int>(std::floor(vc - R / p)) - 1;
  const int r_hi = static_cast<int>(std::ceil(vc + R / p)) + 1;
  bool any = false;
  for (int r = r_lo; r <= r_hi; ++r) {
    const double dv = (r - vc) * p;
    if (dv * dv > reach2(R)) continue;
    // Row buffer: buf[t] = z(r, i0 - K + t), the floor outside the map.
    const bool row_in = r >= 0 && r < g.nv;
    for (int t = 0; t < L + 2 * K; ++t) {
      const int u = i0 - K + t;
      buf[static_cast<std::size_t>(t)] =
          row_in && u >= 0 && u < g.nu ? g.z[static_cast<std::size_t>(r) * g.nu + u] : floor_f;
    }
    for (int du = -K; du <= K; ++du) {
      const double du_mm = du * p - shift_mm;  // toolpoint at u(i) + shift, sample at u(i + du)
      const double d2 = dv * dv + du_mm * du_mm;
      if (d2 > reach2(R)) continue;
      any = true;
      const float k = static_cast<float>(tool_.profile_mm(std::sqrt(d2)));
      const float* src = buf.data() + K + du;
      float* dst = out.data();
      for (int t = 0; t < L; ++t) dst[t] = std::max(dst[t], src[t] - k);
    }
  }
  std::vector<double> res(static_cast<std::size_t>(L));
  if (!any) {  // a tool thinner than the sample spacing between rows: fall back to the general path
    for (int t = 0; t < L; ++t) res[static_cast<std::size_t>(t)] = floor_;
    return res;
  }
  for (int t = 0; t < L; ++t) res[static_cast<std::size_t>(t)] = out[static_cast<std::size_t>(t)];
  return res;
}

std::vector<double> DropCutter::line_x(double y_mm, int i0, int i1, double shift_mm) const {
  return line(gx_, map_.origin_y_mm, y_mm, i0, i1, shift_mm);
}

std::vector<double> DropCutter::line_y(double x_mm, int j0, int j1, double shift_mm) const {
  return line(gy_, map_.origin_x_mm, x_mm, j0, j1, shift_mm);
}

}  // namespace appfab::cam
