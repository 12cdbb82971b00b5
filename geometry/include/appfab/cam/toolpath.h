// Toolpaths: roughing and finishing a height-field design out of a block of stock.
//
// Contract
//   Frames. The design surface z(x, y) is in the model's frame (mm). The stock is a block of
//   stock_x × stock_y × stock_z mm whose footprint is centred on the design's footprint and whose
//   bottom is at model z = 0 (the lens base plane): its top is at z = stock_z. The mill clears
//   everything above the design inside the design footprint grown by the tool radius, down to the
//   design's lowest height (floor) outside the footprint.
//   Origins (Origin): kModel writes model coordinates unchanged; kStockCorner puts (0, 0) at the
//   stock's min-x/min-y corner and kStockCentre at its centre, both with Z = 0 at the stock top
//   (negative into the material). Moves are kept in the model frame; to_output() converts.
//   Operations. Roughing (optional; roughing.cpp): a flat end mill in step-down layers from the
//   stock top, rows along X and a contour pass per layer along the boundary of the region its
//   centre can go down to, leaving `allowance_mm` on the design vertically and half a map pixel
//   sideways (a flat tool of radius R + pixel / 2 lifted by the allowance); with a V-bit
//   finishing tool, no vertical allowance where the V-bit could meet it above its cone (a tall
//   wall's rim), and finishing toolpoints are lifted where the roughing may have left stock above
//   the V-bit's cone within its radius (no shank rub). Finishing (finishing.cpp): raster lines
//   in X, Y or both at `stepover_mm`, toolpoints every pixel / ceil(pixel / 0.01 mm) along each
//   line on the output's coordinate grid, tip heights from the exact drop-cutter (dropcutter.h);
//   each line's points are simplified (a point is dropped when the chord that replaces it passes
//   within chord_tol_mm of it, in XY and vertically). Lines are linked by a
//   drop-cutter path along the boundary (zig-zag) or, between operations and layers, by retracting
//   to safe Z (stock top + safe_clearance_mm), a rapid at safe Z, and a plunge at the plunge feed.
//   Cusp fill (cusp_fill, on by default): after the raster, segments of extra lines along the last
//   raster direction where the raster leaves more than scallop_mm above the surface the tool can
//   reach (beside steps and walls parallel to the lines; cusp_fill.h), nearest first, linked along
//   the surface (in X, then Y) when the next starts within 5 mm, else retract, rapid and plunge.
//   Boundary: every tool centre stays inside the stock footprint shrunk by the tool radius and the
//   clamping margin; a design that does not fit is an error.
//   Resolution: between samples a tool sinks by its profile at the nearest sample (up to pixel/√2
//   away); when that exceeds max_dip_mm the design is refined (refine_triangulated, surface.h)
//   to pixel/n, the smallest n that satisfies it (summary.planning_pixel_mm).
//   Work limits (Error(kInvalidArgument), naming the field, before any toolpoint is computed):
//   stepover_mm, the roughing step-over (rough_stepover_mm, or 40 % of the rough tool's diameter)
//   and stepdown_mm below the machine's coordinate step (or the output's, when coarser: no two
//   lines or layers can be closer than the machine moves); a finishing raster or a roughing
//   (layers x rows x toolpoints per row) of more than kMaxPlanToolpoints toolpoints.
//   Checks (Error(kInvalidArgument), naming the values): the design taller than the stock or the
//   machine's Z travel, a stock footprint smaller than design + 2 (R + clamp margin), a step-over
//   not below the tool's cutting width, feeds or spindle outside the machine's ranges, a feature
//   the finishing tool cannot reach (reach_tol_mm; reported with its x, y and depth).
//   Summary: toolpoints (cutting moves), estimated_minutes (moves at their feeds; rapids at the
//   machine's rapid rates; each axis limited by its own maximum), bounds_mm of the output
//   coordinates, max_gouge_mm (the largest depth by which the toolpath's tool positions cut below
//   the sampled design, from the planner's own check), scallop_mm (Tool::scallop_height_mm).
#pragma once

#include <string>
#include <vector>

#include "appfab/cam/machine.h"
#include "appfab/cam/tool.h"
#include "appfab/io/heightmap.h"

namespace appfab::cam {

// The most toolpoints one operation of a plan may have (estimated before planning): about 17 us of
// planning each (docs/cam_validation.md §1: the 100 mm lens, 4.6e6 toolpoints in 78.9 s CPU), so 5e7
// is some 14 minutes of planning, up to 2 GB of moves, and 14 hours of milling at 10 mm/s with
// 0.01 mm between toolpoints (docs/conventions.md, "Work limits").
inline constexpr double kMaxPlanToolpoints = 5e7;
// The most raster lines of one pass (a guard for any caller of the line placement).
inline constexpr double kMaxLinesPerPass = 1e6;

enum class Origin { kModel, kStockCorner, kStockCentre };
enum class Raster { kX, kY, kBoth };

Origin parse_origin(const std::string& s);  // "model", "stock-corner", "stock-centre"
std::string origin_name(Origin o);
Raster parse_raster(const std::string& s);  // "x", "y", "both"
std::string raster_name(Raster r);

// What a job uses when it names no machine profile (load_machine) or finishing tool (parse_tool):
// the Roland EGX-600 and a 30-degree V-bit with a 0.1 mm tip flat (its cutting diameter from
// data/cam/tools.json). The `appfab cam` commands' defaults.
inline constexpr const char* kDefaultMachine = "roland-egx600";
inline constexpr const char* kDefaultFinishingTool = "vbit:30:0.1";

// The coordinate step of a toolpath language as post.h writes it (PlanOptions::output_step_mm):
// RML-1 0.01 mm (integer coordinates in 1/100 mm), G-code 0.001 mm (3 decimals).
double output_step_mm(Language language);
// The language a plan is written in: the machine's, or `format` ("rml", "gcode"; "" = the machine's).
// Error(kInvalidArgument) naming `option` for another name, or a language the machine does not take.
Language output_language(const Machine& machine, const std::string& format, const std::string& option);

struct Stock {
  double x_mm = 0, y_mm = 0, z_mm = 0;
  double clamp_margin_mm = 0;  // band along each side the tool must not enter (clamps)
  double safe_clearance_mm = 5.0;
};

struct PlanOptions {
  std::string job = "appfab-cam";
  Tool tool;                     // finishing tool
  bool rough = false;            // roughing with rough_tool first
  Tool rough_tool;               // a flat end mill
  double stepover_mm = 0.2;      // finishing
  double rough_stepover_mm = 0;  // 0: 40 % of the roughing tool diameter
  double stepdown_mm = 2.0;      // roughing layer depth
  double allowance_mm = 0.3;     // roughing stock allowance
  double chord_tol_mm = 0.002;   // collinear-point simplification
  double reach_tol_mm = 0.1;     // unreachable-feature threshold (see contract)
  double max_dip_mm = 0.002;     // a coarser map is resampled (see contract)
  Raster raster = Raster::kX;
  // Extra line segments along the last raster direction where the raster leaves more than
  // scallop_mm above the reachable surface (cusp_fill.h); summary.cusp_fill_segments counts them.
  bool cusp_fill = true;
  // The output's coordinate step (RML-1: 0.01 mm, G-code: 0.001 mm). Toolpoints are placed on this
  // grid in the output frame and their tip heights computed there, so the writers' rounding moves no
  // point sideways (Z is rounded upwards, away from the design).
  double output_step_mm = 0.001;
  Stock stock;
  Origin origin = Origin::kStockCorner;
  void validate() const;
};

enum class MoveType { kRapid, kFeed };

struct Move {
  MoveType type = MoveType::kFeed;
  double x_mm = 0, y_mm = 0, z_mm = 0;  // model frame
  double feed_mm_per_s = 0;             // kFeed only
};

struct Setup {  // what a reader of the toolpath needs to map it back to the design
  Origin origin = Origin::kStockCorner;
  double stock_x0_mm = 0, stock_y0_mm = 0;  // model frame: min corner of the stock footprint
  Stock stock;
  double offset_x_mm = 0, offset_y_mm = 0, offset_z_mm = 0;  // output = model - offset
  double safe_z_mm = 0;                                      // model frame
};

struct Operation {
  std::string name;  // "rough", "finish"
  Tool tool;
  std::vector<Move> moves;
};

struct Bounds {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0, z_min = 0, z_max = 0;
};

struct PlanSummary {
  long toolpoints = 0;
  double estimated_minutes = 0;
  Bounds bounds_mm;  // output frame
  double max_gouge_mm = 0;
  double scallop_mm = 0;
  double unreached_mm = 0;  // largest residual the finishing tool leaves where it cannot reach
  long points_before_simplify = 0;
  double planning_pixel_mm = 0;  // the height map's pixel the drop-cutter worked on
  long cusp_fill_segments = 0;   // extra finishing segments (PlanOptions::cusp_fill)
  double cusp_excess_mm = 0;     // the planner's estimate of max (cut - reachable) after them (0: not run)
};

struct Plan {
  std::string job;
  Machine machine;
  Setup setup;
  std::vector<Operation> operations;
  PlanSummary summary;
};

Plan plan_toolpath(const HeightMap& design, const Machine& machine, const PlanOptions& options);

// Time of a move list at the machine's rates, in seconds, starting from `from` (model frame).
double estimate_seconds(const std::vector<Move>& moves, const Machine& machine, const Move& from);

// Drops interior points of a polyline that lie within tol_mm of the chord that replaces them, in
// XY and vertically (Z against the chord over the point); keeps the end points. Exposed for tests.
std::vector<Move> simplify(const std::vector<Move>& points, double tol_mm);

}  // namespace appfab::cam
