// Drop-cutter on a height map: the lowest tool-tip height at which the tool touches the surface.
//
// Contract
//   The surface is the set of height-map samples (HeightMap convention), padded outside the map
//   with `floor_z_mm` (the level the CAM clears to around the design). For a tool axis at (x, y)
//   the tip height is
//       tip(x, y) = max over samples s with |s - (x, y)| <= R + m of  z_s - profile(|s - (x, y)|)
//   (Tool::profile_mm, which clamps the distance to R), exact for the flat, ball and V-bit shapes on
//   the sampled surface: the tool touches at least one sample and no sample lies above the tool
//   surface (no gouge). Between samples the surface is unknown; the error there is bounded by the
//   map's resolution. m = rim_margin_mm (default 1 nm, so that a sample at R that rounding puts a
//   hair outside still counts, as the verifier's r <= R does) also takes samples just beyond the
//   rim as if at the rim: a straight move between two toolpoints passes a sample closer than either
//   end does, by up to s^2 / (8 R) for toolpoints s apart (the sagitta), so a sample that the
//   tool's rim grazes between them (at exactly R: the planner's toolpoints lie on the map's columns,
//   R from a column when R is a multiple of the pixel) is seen from the nearer end when
//   m >= s^2 / (8 R) (plan_toolpath passes that for its toolpoint spacing). 0 <= m < pixel.
//   tip_at() takes any (x, y); line_x()/line_y() compute a whole raster line at once, with the
//   toolpoints on the map's sample columns (line_x: x = x_mm(i), i in [i0, i1]) or rows (line_y),
//   at an arbitrary y (or x), optionally all shifted along the line by shift_mm (|shift| < pixel);
//   they are the fast path (vectorised max-plus over the tool's kernel). tip_at skips the tiles of
//   samples that cannot raise the tip (their maximum less the profile at their nearest point is no
//   higher than the best so far): the same result as evaluating every sample.
//   Indices may lie outside the map (the padding then applies).
//   Errors: Error(kInvalidArgument) for an invalid map or tool, or a margin outside [0, pixel).
#pragma once

#include <vector>

#include "appfab/cam/tool.h"
#include "appfab/io/heightmap.h"

namespace appfab::cam {

class DropCutter {
 public:
  static constexpr double kDefaultRimMarginMm = 1e-6;
  DropCutter(const HeightMap& map, const Tool& tool, double floor_z_mm,
             double rim_margin_mm = kDefaultRimMarginMm);

  double tip_at(double x_mm, double y_mm) const;
  // Tip heights at x = map.x_mm(i) + shift_mm for i = i0..i1, at the given y (i1 - i0 + 1 values).
  std::vector<double> line_x(double y_mm, int i0, int i1, double shift_mm = 0) const;
  // Tip heights at y = map.y_mm(j) + shift_mm for j = j0..j1, at the given x.
  std::vector<double> line_y(double x_mm, int j0, int j1, double shift_mm = 0) const;

  const HeightMap& map() const { return map_; }
  const Tool& tool() const { return tool_; }
  double floor_z_mm() const { return floor_; }
  double rim_margin_mm() const { return margin_; }

 private:
  struct Grid {  // padded copy, row-major, rows along the fast axis
    int nu = 0, nv = 0, pad = 0;
    std::vector<float> z;
    const float* row(int v) const {
      return z.data() + static_cast<std::size_t>(v + pad) * (nu + 2 * pad) + pad;
    }
  };
  std::vector<double> line(const Grid& g, double origin_v, double v_mm, int i0, int i1,
                           double shift_mm) const;
  static constexpr int kTile = 6;  // tip_at skips tiles of kTile x kTile samples by their maximum
  HeightMap map_;
  Tool tool_;
  double floor_;
  double margin_;
  double reach2_;  // (R + margin)^2: samples within count
  Grid gx_, gy_;   // gy_ is the transpose (rows along y)
  int tiles_x_ = 0;
  std::vector<float> tile_max_;
};

}  // namespace appfab::cam
