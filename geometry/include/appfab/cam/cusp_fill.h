// Cusp fill: extra finishing lines where a raster leaves more than its scallop above the best
// surface its tool can leave (spec §4.5).
//
// Contract
//   Grid. Everything is on the drop-cutter's map grid (DropCutter::map(): nx x ny samples at
//   pixel p, model frame, mm); K = ceil(R / p) for the tool radius R.
//   reach_envelope(dc): the tool's tip height at every sample and K samples around the map (the
//   map's padding at the floor, as DropCutter), and env(c) = min over those tips t within R of
//   tip(t) + profile(|c - t|) on every sample c: the lowest surface any toolpath with this tool can
//   leave there (the design's opening by the tool on the sample grid; env >= design).
//   CuspEstimate: the surface a set of raster lines leaves, estimated from each line's tips at its
//   toolpoints on the map's columns (rows, for lines along Y) shifted by shift_mm along the line:
//   cut(c) = min over those toolpoints t within R of tip(t) + profile(|c - t|). The moves between
//   toolpoints cut at least as low as their ends, so the toolpath's surface is at most this plus the
//   toolpath's own rounding (chord tolerance, output grid). excess(c) = cut(c) - env(c) >= 0.
//   fills(along, limit_mm, snap): where excess(c) > limit_mm, the tool position that gives env(c)
//   (the tip sample minimising tip + profile, the nearest of equal ones) is where a line must pass;
//   fills returns segments of lines along the same axis at those positions' across coordinates
//   (snapped by `snap`, the planner's output grid), over their along positions widened by half the
//   tool radius, merged where they lie within R; a segment that a line added before already covers is
//   left out. Adding the segments (add) and calling fills again refines further.
//   Why: beside a wall or a step steeper than the tool's flank (facet steps, the lens's rim), the
//   raster line nearest it rides on the wall's top edge, and the tool position that cuts the fillet
//   at the foot of the wall (tip on the foot, flank against the edge) lies between two lines: up to
//   a step-over x the flank's slope (0.75 mm for a 30-degree V-bit at 0.2 mm) stays above it. Past
//   a wall taller than a V-bit's cone the reachable strip at its foot is narrower than a sample.
//   Errors: Error(kInvalidArgument) for a line outside the grid's padding or a mismatched direction.
#pragma once

#include <functional>
#include <vector>

#include "appfab/cam/dropcutter.h"

namespace appfab::cam {

struct ReachEnvelope {
  int nx = 0, ny = 0, K = 0;
  std::vector<float> tip;  // (nx + 2K) x (ny + 2K), row-major: sample (i, j) at (j + K) * (nx + 2K) + i + K
  std::vector<float> env;  // nx x ny, row-major (HeightMap layout)
  float tip_at(int i, int j) const { return tip[static_cast<std::size_t>(j + K) * (nx + 2 * K) + (i + K)]; }
};
ReachEnvelope reach_envelope(const DropCutter& dc);

// A raster line's toolpoints for the estimate: at `across_mm` (y of a line along X, x of a line
// along Y), along the line at map column (row) k0 + t plus shift_mm, tip heights tip_mm[t].
struct RasterLine {
  double across_mm = 0;
  int k0 = 0;
  double shift_mm = 0;
  std::vector<float> tip_mm;
};

struct FillSegment {
  double across_mm = 0, u0_mm = 0, u1_mm = 0;  // along the line from u0 to u1 (model frame)
};

class CuspEstimate {
 public:
  // Keeps references to dc and reach (both must outlive it).
  CuspEstimate(const DropCutter& dc, const ReachEnvelope& reach);
  void add(bool along_x, const RasterLine& line);
  double max_excess_mm() const;  // over the map
  std::vector<FillSegment> fills(bool along_x, double limit_mm,
                                 const std::function<double(double)>& snap_across);

 private:
  void set_layout(bool along_x);  // rows along the lines' axis (transposes cut_ and env_)
  const DropCutter& dc_;
  const ReachEnvelope& reach_;
  bool rows_x_ = true;            // cut_/env_ rows run along X (HeightMap layout) or along Y
  std::vector<float> cut_, env_;  // current layout
  struct Covered {
    bool along_x;
    double across_mm, u0_mm, u1_mm;
  };
  std::vector<Covered> lines_;
};

}  // namespace appfab::cam
