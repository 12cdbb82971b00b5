#include "appfab/cam/dropcutter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "appfab/core/error.h"

namespace appfab::cam {

// A sample at the tool's radius counts as under the tool (the verifier's r <= R), also when rounding
// puts it a hair outside, and so do samples within the rim margin beyond it (dropcutter.h): samples
// up to R + margin are taken (the profile clamps r to R).
DropCutter::DropCutter(const HeightMap& map, const Tool& tool, double floor_z_mm, double rim_margin_mm)
    : map_(map), tool_(tool), floor_(floor_z_mm), margin_(rim_margin_mm) {
  map_.validate();
  tool_.validate();
  require(std::isfinite(floor_z_mm), "floor_z_mm", floor_z_mm, "must be finite");
  require(rim_margin_mm >= 0 && rim_margin_mm < map_.pixel_mm, "drop-cutter rim_margin_mm", rim_margin_mm,
          "must be in [0, pixel)");
  reach2_ = (tool_.radius_mm() + margin_) * (tool_.radius_mm() + margin_);
  gx_.nu = map_.nx;
  gx_.nv = map_.ny;
  gx_.z = map_.z_mm;
  gy_.nu = map_.ny;
  gy_.nv = map_.nx;
  gy_.z.resize(gx_.z.size());
  for (int j = 0; j < map_.ny; ++j)
    for (int i = 0; i < map_.nx; ++i) gy_.z[static_cast<std::size_t>(i) * map_.ny + j] = map_.at(i, j);
  tiles_x_ = (map_.nx + kTile - 1) / kTile;
  const int tiles_y = (map_.ny + kTile - 1) / kTile;
  tile_max_.assign(static_cast<std::size_t>(tiles_x_) * tiles_y, -std::numeric_limits<float>::infinity());
  for (int j = 0; j < map_.ny; ++j)
    for (int i = 0; i < map_.nx; ++i) {
      float& t = tile_max_[static_cast<std::size_t>(j / kTile) * tiles_x_ + i / kTile];
      t = std::max(t, map_.at(i, j));
    }
}

double DropCutter::tip_at(double x_mm, double y_mm) const {
  const double R = tool_.radius_mm(), p = map_.pixel_mm;
  const int i_lo = static_cast<int>(std::floor((x_mm - R - map_.origin_x_mm) / p - 0.5)) - 1;
  const int i_hi = static_cast<int>(std::ceil((x_mm + R - map_.origin_x_mm) / p - 0.5)) + 1;
  const int j_lo = static_cast<int>(std::floor((y_mm - R - map_.origin_y_mm) / p - 0.5)) - 1;
  const int j_hi = static_cast<int>(std::ceil((y_mm + R - map_.origin_y_mm) / p - 0.5)) + 1;
  const Profile profile = tool_.profile();
  double best = -std::numeric_limits<double>::infinity();
  auto sample = [&](int i, int j, double z) {
    const double dx = map_.x_mm(i) - x_mm, dy = map_.y_mm(j) - y_mm;
    const double r2 = dx * dx + dy * dy;
    if (r2 <= reach2_) best = std::max(best, z - profile(std::sqrt(r2)));
  };
  // Samples outside the map are the padding, flat at the floor level: of those, the one nearest the
  // axis gives the most (the profile grows with the distance). The nearest sample overall if it is
  // outside; otherwise the nearest one in the columns / rows just beyond the map.
  const int ic = static_cast<int>(std::lround((x_mm - map_.origin_x_mm) / p - 0.5));
  const int jc = static_cast<int>(std::lround((y_mm - map_.origin_y_mm) / p - 0.5));
  const bool centre_in = ic >= 0 && jc >= 0 && ic < map_.nx && jc < map_.ny;
  if (!centre_in) {
    sample(ic, jc, floor_);
  } else {
    if (i_lo < 0) sample(-1, jc, floor_);
    if (i_hi >= map_.nx) sample(map_.nx, jc, floor_);
    if (j_lo < 0) sample(ic, -1, floor_);
    if (j_hi >= map_.ny) sample(ic, map_.ny, floor_);
  }
  // Samples in the map, a tile of kTile x kTile at a time, the tile under the axis first: a tile is
  // skipped when its highest sample less the profile at its nearest point cannot beat the best so
  // far (exact: every sample of it lies at least that far away and no higher).
  const int a0 = std::max(i_lo, 0), a1 = std::min(i_hi, map_.nx - 1);
  const int b0 = std::max(j_lo, 0), b1 = std::min(j_hi, map_.ny - 1);
  if (a0 <= a1 && b0 <= b1) {
    auto tile = [&](int ti, int tj) {
      const int u0 = std::max(a0, ti * kTile), u1 = std::min(a1, ti * kTile + kTile - 1);
      const int v0 = std::max(b0, tj * kTile), v1 = std::min(b1, tj * kTile + kTile - 1);
      const double ex = std::max({map_.x_mm(u0) - x_mm, x_mm - map_.x_mm(u1), 0.0});
      const double ey = std::max({map_.y_mm(v0) - y_mm, y_mm - map_.y_mm(v1), 0.0});
      const double d2 = ex * ex + ey * ey;
      if (d2 > reach2_) return;
      if (static_cast<double>(tile_max_[static_cast<std::size_t>(tj) * tiles_x_ + ti]) -
              profile(std::sqrt(d2)) <=
          best)
        return;
      for (int j = v0; j <= v1; ++j)
        for (int i = u0; i <= u1; ++i) sample(i, j, static_cast<double>(map_.at(i, j)));
    };
    const int tc_i = std::clamp(ic, a0, a1) / kTile, tc_j = std::clamp(jc, b0, b1) / kTile;
    tile(tc_i, tc_j);
    for (int tj = b0 / kTile; tj <= b1 / kTile; ++tj)
      for (int ti = a0 / kTile; ti <= a1 / kTile; ++ti)
        if (ti != tc_i || tj != tc_j) tile(ti, tj);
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
    if (dv * dv > reach2_) continue;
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
      if (d2 > reach2_) continue;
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
