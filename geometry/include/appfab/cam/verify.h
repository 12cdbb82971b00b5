// The toolpath verifier: an independent check of an RML-1 or G-code file against the design.
//
// Contract
//   Independent of the generator: its own parsers (appfab/cam/parse_toolpath.h), its own tool
//   geometry, and its own material-removal simulation on a height-map (dexel) stock at the design's
//   pixel size: every move sweeps the real tool shape along its segment and
//   each stock cell keeps the lowest tool-surface height over it (the minimum over the segment is
//   found exactly: the tool surface height over a cell is convex along a linear move). A move only
//   evaluates the cells its tool can reach: the stock keeps the maxima of its 8 x 8 and 64 x 64 cell
//   blocks, and a block or cell is skipped when the lowest the tool surface can come there (the
//   move's lowest tip height plus the tool's profile at the XY distance to the segment) is above its
//   stock; the result equals evaluating every cell under the tool (options.brute_force).
//   It reports, over the design footprint, the machined surface minus the design: max (material
//   left), RMS, and the deepest gouge (below the design); and lists violations: a gouge deeper than
//   gouge_tol_mm, a move outside the machine's work area or Z travel, a cutting move whose tool
//   leaves the stock footprint or goes below the stock bottom, a rapid move that cuts material
//   (more than rapid_tol_mm), material met above a V-bit's cone (its shank rubs; more than
//   rapid_tol_mm), a cutting move with the spindle off, feeds or spindle speed outside
//   the machine's limits, and an incomplete or foreign job: a file in a language the machine does
//   not take (its profile's "language"), a G-code file without its program end (M2/M30), a file
//   that ends with the spindle on, or one with fewer or more operations than its summary
//   (<file>.json) lists — what a file cut short (a failed copy or transfer) looks like. Each
//   violation is typed (Violation: its kind, the file's line, the value at fault, where) and
//   carries the message the CLI prints; the first max_violations_listed are kept, all are counted.
//   ok == (violation_count == 0).
//   The stock and origin come from the file's "(appfab-setup ...)" header (G-code) or the summary
//   written beside it (<file>.json, RML-1 and G-code), both read by post.h's set-up reader; a
//   summary beside the file is read whole (cam::read_summary), so a damaged one is an error.
//   write_png: a shaded (Lambertian, light from the upper left) picture of the simulated surface.
//   Errors: Error(kFormat) for a file the parsers reject (naming the line) and for a damaged set-up
//   ("'job.rml.json': setup.offset_mm: missing field", "'job.nc': appfab-setup.stock_mm[1]: must be
//   a finite number, got null (NaN or infinity)"), Error(kNotFound) when no setup is available.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "appfab/cam/machine.h"
#include "appfab/cam/parse_toolpath.h"
#include "appfab/cam/toolpath.h"
#include "appfab/io/heightmap.h"

namespace appfab::cam {

struct VerifyOptions {
  double gouge_tol_mm = 0.01;
  double rapid_tol_mm = 0.001;
  int max_violations_listed = 20;
  // Evaluate every stock cell within the tool's radius of every move (the slow reference the tests
  // compare the fast, exact skipping against; the results are identical).
  bool brute_force = false;
  // Compare the machined surface also with reachable_surface(design, last tool).
  bool reach_analysis = true;
  double unreached_tol_mm = 0.01;  // material left where the tool cannot reach, counted as area
  // Error(kInvalidArgument) naming the field: the tolerances finite and >= 0 (a NaN tolerance would
  // pass every comparison and switch its check off), max_violations_listed >= 0.
  void validate() const;
};

// The largest value of a quantity over the design footprint and where it is (model frame, mm).
struct Extremum {
  double mm = 0, x_mm = 0, y_mm = 0;
  void offer(double v_mm, double at_x_mm, double at_y_mm) {  // keeps the first of equal values
    if (v_mm > mm) mm = v_mm, x_mm = at_x_mm, y_mm = at_y_mm;
  }
};

enum class ViolationKind {
  kLanguage,        // the file's language is not the machine's
  kNoProgramEnd,    // G-code without M2/M30 (line: the last line with a command)
  kSpindleOnAtEnd,  // the job ends with the spindle on (line: the last line with a command)
  kOperationCount,  // value: the file's operations, other than its summary lists
  kStockCoverage,   // the stock does not cover the design
  kFeed,            // value: the feed (mm/s) outside the machine's XY range
  kZSpeed,          // value: the Z speed (mm/s) above the machine's
  kOutsideStock,    // the tool leaves the stock footprint below the stock top
  kBelowStock,      // value: z (file frame, mm) below the stock bottom
  kSpindleSpeed,    // value: the spindle (rpm) outside the machine's range
  kShankRub,        // value: material (mm) above the tool's cutting length
  kRapidCut,        // value: material (mm) a rapid move cuts
  kSpindleOff,      // value: material (mm) cut with the spindle off
  kWorkArea,        // the moves span more than the machine's work area
  kZTravel,         // value: the moves' Z span (mm), more than the machine's Z travel
  kGouge,           // value: the deepest gouge (mm) below the design, over gouge_tol_mm
};

struct Violation {
  ViolationKind kind = ViolationKind::kGouge;
  int line = 0;         // the file's line at fault; 0 where the whole job is
  double value = 0;     // the quantity at fault (ViolationKind says which; 0 where none)
  std::string where;    // the place, as the message names it ("x 1, y 2"; empty where none)
  std::string message;  // the whole message, as the CLI prints it
  bool operator==(const Violation&) const = default;
};

struct VerifyReport {
  long moves = 0, cutting_moves = 0;
  Extremum deviation;  // max (machined - design) over the footprint
  double rms_deviation_mm = 0;
  Extremum gouge;  // max (design - machined), >= 0
  // Against the best surface the last operation's tool can leave (reachable_surface): max (machined
  // - reachable), the cusps the step-over leaves, which the scallop formula predicts; and where the
  // design is narrower than the tool (reachable - design > 0), the largest such residual, where it
  // is, and the area over unreached_tol_mm. Neither is a gouge; both 0 without reach_analysis.
  Extremum reachable_deviation, unreached;
  double unreached_area_mm2 = 0;
  double max_feed_mm_per_s = 0, max_spindle_rpm = 0;
  Bounds bounds_mm;                   // file frame
  std::vector<Violation> violations;  // the first VerifyOptions::max_violations_listed
  long violation_count = 0;
  HeightMap machined;  // the simulated stock top, model frame
  bool ok() const { return violation_count == 0; }
};

// The tool as the verifier sees it (its own shape code), from the CLI's spec string.
struct VerifierTool {
  enum class Shape { kFlat, kBall, kVBit };
  Shape shape = Shape::kFlat;
  double radius_mm = 0, tip_radius_mm = 0, cone_slope = 0;  // cone_slope = 1 / tan(a/2)
  // Above the tip, the cutting edges end here and the shank (of the same diameter) begins: a V-bit's
  // cone length; unknown (infinite) for ball and flat end mills (the tool data give no flute length).
  double cutting_length_mm = std::numeric_limits<double>::infinity();
  double height_at(double r_mm) const;
  // The largest distance from the axis at which the tool surface is less than dz_mm above its tip
  // (its radius where it is everywhere lower); -1 for dz_mm <= 0.
  double reach_mm(double dz_mm) const;
};
VerifierTool verifier_tool(const std::string& spec);

// The best surface a tool can leave on the design (the design's morphological opening by the tool
// shape, same grid): the drop-cutter tip height at every sample (and a tool radius around the map,
// where the design is its lowest level), tip(t) = max_q design(q) - h(|q - t|), then
// env(c) = min_t tip(t) + h(|c - t|) over tips within the tool radius. env >= design; env - design
// is the material no toolpath with this tool can remove (features narrower than the tool).
HeightMap reachable_surface(const HeightMap& design, const VerifierTool& tool);

// tool_specs: one spec per operation, in order; operation k starts with the (k+1)-th spindle
// start (M3 / !MC1) and the last spec also serves any later operation.
VerifyReport verify_toolpath(const std::string& toolpath_path, const Machine& machine,
                             const std::vector<std::string>& tool_specs, const HeightMap& design,
                             const VerifyOptions& options = {});
void write_verify_png(const std::string& path, const VerifyReport& report);

}  // namespace appfab::cam
