// Internal to geometry/cam (not installed): the planner's phases and the pieces that toolpath.cpp,
// roughing.cpp and finishing.cpp share. Contract: as in appfab/cam/toolpath.h; every function here
// is defined in toolpath.cpp except plan_roughing (roughing.cpp) and FinishingReach and
// plan_finishing (finishing.cpp).
//
// plan_toolpath's phases, in order: check_job (every check, before any toolpoint is computed),
// make_setup, FinishingReach (the finishing tool's drop-cutter; refuses a feature it cannot reach),
// plan_roughing, plan_finishing, summarize.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "appfab/cam/cusp_fill.h"
#include "appfab/cam/dropcutter.h"
#include "appfab/cam/toolpath.h"

namespace appfab::cam::detail {

struct Region {  // tool-centre region, model frame
  double x0, x1, y0, y1;
};

// Indices of the map's sample columns whose centres lie in [lo, hi] (may extend beyond the map).
std::pair<int, int> sample_span(double lo, double hi, double origin, double p);
// lo, lo + step, ... and hi.
std::vector<double> line_positions(double lo, double hi, double step);

class Builder {
 public:
  Builder(std::vector<Move>& moves, double safe_z) : moves_(moves), safe_z_(safe_z) {}
  void rapid(double x, double y, double z) { moves_.push_back({MoveType::kRapid, x, y, z, 0}); }
  void feed(double x, double y, double z, double f) { moves_.push_back({MoveType::kFeed, x, y, z, f}); }
  // Retract, rapid at safe Z, plunge to the first point; then cut along the polyline.
  void pass(const std::vector<Move>& pts, const Tool& tool, bool link_from_previous) {
    if (pts.empty()) return;
    if (!link_from_previous) {
      retract();
      rapid(pts.front().x_mm, pts.front().y_mm, safe_z_);
      feed(pts.front().x_mm, pts.front().y_mm, pts.front().z_mm, tool.plunge_mm_per_s);
    }
    for (std::size_t k = link_from_previous ? 0 : 1; k < pts.size(); ++k) {
      const Move& p = pts[k];
      const double dz = p.z_mm - (moves_.empty() ? p.z_mm : moves_.back().z_mm);
      const double dxy =
          moves_.empty() ? 0 : std::hypot(p.x_mm - moves_.back().x_mm, p.y_mm - moves_.back().y_mm);
      // Mostly-downward moves go at the plunge feed.
      const double f = (dz < 0 && -dz > dxy) ? tool.plunge_mm_per_s : tool.feed_mm_per_s;
      feed(p.x_mm, p.y_mm, p.z_mm, f);
    }
  }
  bool empty() const { return moves_.empty(); }
  const Move& last() const { return moves_.back(); }
  void retract() {
    if (!moves_.empty() && moves_.back().z_mm < safe_z_)
      rapid(moves_.back().x_mm, moves_.back().y_mm, safe_z_);
  }

 private:
  std::vector<Move>& moves_;
  double safe_z_;
};

// Puts model-frame XY on the output's coordinate grid (output = model - offset).
struct Snap {
  double step = 0.001, off_x = 0, off_y = 0;
  double x(double v) const { return std::round((v - off_x) / step) * step + off_x; }
  double y(double v) const { return std::round((v - off_y) / step) * step + off_y; }
  // Snaps a toolpoint; recomputes its tip height when it moved.
  void apply(const DropCutter& dc, Move& m) const {
    const double sx = x(m.x_mm), sy = y(m.y_mm);
    if (std::abs(sx - m.x_mm) > 1e-12 || std::abs(sy - m.y_mm) > 1e-12) {
      m.x_mm = sx, m.y_mm = sy;
      m.z_mm = dc.tip_at(sx, sy);
    }
  }
};

// The steepest the tip height can change along a line without a cliff: the tool profile's slope
// short of its rim (a V-bit's cone, a ball near its equator; 0 for a flat end).
double profile_slope(const Tool& tool);
// Whether the tip height may fall off a cliff between neighbouring toolpoints a and b: their
// heights differ by more than the tool's profile allows over their XY distance, plus tol_mm.
bool is_cliff(const Tool& tool, const Move& a, const Move& b, double tol_mm);
// The corner of the step between a and b: across at the higher height, then down (or up, then
// across).
Move step_corner(const Move& a, const Move& b);
// Inserts a step_corner between neighbouring toolpoints where is_cliff (toolpath.cpp).
std::vector<Move> step_cliffs(const DropCutter& dc, const std::vector<Move>& pts, double tol_mm);
// A length as a user writes one (6 significant digits), for messages.
std::string fmt(double v);

// The lowest tip height at which the finishing V-bit meets no stock above its cone: the highest
// stock the roughing can have left within its radius, less the cone (less chord_tol_mm, which the
// simplified moves may pass below a toolpoint). S is an upper bound of the stock on the map's sample
// nodes: the stock top, less every roughing feed move's higher end (plus the output step the
// writer may round Z up by) at the nodes within the flat end's radius of it. coarse is the highest S
// within radius_mm + a pixel, at every node of the finishing region (looked up at the nearest);
// where that asks for a lift, the highest S within radius_mm (R + the finishing moves' length, so
// that every cell within R of a move is counted) of the point itself is used.
struct ShankGuard {
  HeightMap S, coarse;  // coarse: on the finishing region's nodes, already less the cone
  double z_top_mm = 0, radius_mm = 0, cone_mm = 0;         // cone_mm: the cone less chord_tol_mm
  double at(double x_mm, double y_mm, double z_mm) const;  // the lowest tip allowed, at least z_mm
  void raise(std::vector<Move>& pts) const {               // finishing toolpoints lifted to at()
    for (Move& m : pts) m.z_mm = at(m.x_mm, m.y_mm, m.z_mm);
  }
  bool empty() const { return coarse.z_mm.empty(); }
};

// The roughing operation (roughing.cpp): flat end mill in step-down layers from z_top, clearing the
// region `reg` of tool centres; summary.points_before_simplify is counted up. With a V-bit
// finishing tool, `guard` (when given) is filled for the finishing region (the map grown by R).
Operation plan_roughing(const HeightMap& design, const PlanOptions& opt, const Snap& snap, const Region& reg,
                        double z_top, double zmin, double safe_z, PlanSummary& summary, ShankGuard* guard);

// A job that check_job has accepted: the map the drop-cutter works on and the frame every operation
// works in (model frame, mm).
struct Job {
  HeightMap design;                 // the planning map: the design, refined until the tool dips <= max_dip_mm
  double zmin_mm = 0, zmax_mm = 0;  // its height range
  double z_bottom_mm = 0, z_top_mm = 0;     // the stock: bottom at min(0, zmin), top at bottom + stock z
  double safe_z_mm = 0;                     // stock top + safe clearance
  Region footprint{0, 0, 0, 0};             // the design's footprint
  double centre_x_mm = 0, centre_y_mm = 0;  // its centre, where the stock's footprint is centred
  double stock_x0_mm = 0, stock_y0_mm = 0;  // the stock footprint's min corner
};

// Every check of toolpath.h's contract (options, machine steps, work limits, tool against pixel,
// feeds, stock, Z travel, a V-bit's cone), in that order; Error(kInvalidArgument) naming the value.
Job check_job(const HeightMap& design, const Machine& machine, const PlanOptions& opt);
// The set-up written with the toolpath (origin, stock, offsets, safe Z).
Setup make_setup(const Job& job, const PlanOptions& opt);
// The region of tool centres the roughing clears.
Region roughing_region(const Job& job, const PlanOptions& opt);
// Toolpoints, estimated minutes and the bounds (output frame) of plan.operations.
void summarize(Plan& plan);

struct Residual {
  double max_mm = 0, x_mm = 0, y_mm = 0;
};

// The finishing tool on the planning map (finishing.cpp): its drop-cutter, the best surface it can
// leave (cusp_fill.h) and the largest residual it leaves where it cannot reach; the constructor
// throws Error(kInvalidArgument) naming the place when that is more than reach_tol_mm.
struct FinishingReach {
  FinishingReach(const Job& job, const PlanOptions& opt);
  DropCutter dc;
  ReachEnvelope env;
  Residual unreached;
};

// The finishing operation (finishing.cpp): raster lines, their links and the cusp fill; counts up
// summary.points_before_simplify and cusp_fill_segments and sets max_gouge_mm and cusp_excess_mm.
Operation plan_finishing(const Job& job, const FinishingReach& reach, const PlanOptions& opt,
                         const Snap& snap, const ShankGuard& guard, PlanSummary& summary);

}  // namespace appfab::cam::detail
