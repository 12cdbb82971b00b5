// The planner (contract in appfab/cam/toolpath.h): its phases, check_job, make_setup, the roughing
// (roughing.cpp), the finishing (finishing.cpp) and summarize, and the pieces they share.
#include "appfab/cam/toolpath.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "appfab/cam/dropcutter.h"
#include "appfab/cam/surface.h"
#include "appfab/core/error.h"
#include "toolpath_internal.h"

namespace appfab::cam {

Origin parse_origin(const std::string& s) {
  if (s == "model") return Origin::kModel;
  if (s == "stock-corner") return Origin::kStockCorner;
  if (s == "stock-centre" || s == "stock-center") return Origin::kStockCentre;
  throw Error(ErrorCode::kInvalidArgument,
              "origin = '" + s + "': expected model, stock-corner or stock-centre");
}

std::string origin_name(Origin o) {
  switch (o) {
    case Origin::kModel: return "model";
    case Origin::kStockCorner: return "stock-corner";
    case Origin::kStockCentre: return "stock-centre";
  }
  return "model";
}

Raster parse_raster(const std::string& s) {
  if (s == "x") return Raster::kX;
  if (s == "y") return Raster::kY;
  if (s == "both") return Raster::kBoth;
  throw Error(ErrorCode::kInvalidArgument, "raster = '" + s + "': expected x, y or both");
}

std::string raster_name(Raster r) {
  switch (r) {
    case Raster::kX: return "x";
    case Raster::kY: return "y";
    case Raster::kBoth: return "both";
  }
  return "x";
}

double output_step_mm(Language language) { return language == Language::kRml1 ? 0.01 : 0.001; }

Language output_language(const Machine& machine, const std::string& format, const std::string& option) {
  Language lang = machine.language;
  if (format == "rml")
    lang = Language::kRml1;
  else if (format == "gcode")
    lang = Language::kGcode;
  else if (!format.empty())
    throw Error(ErrorCode::kInvalidArgument, option + " = '" + format + "': expected rml or gcode");
  if (lang != machine.language)
    throw Error(ErrorCode::kInvalidArgument, option + " = '" + format + "': machine '" + machine.name +
                                                 "' takes " +
                                                 (machine.language == Language::kRml1 ? "rml" : "gcode") +
                                                 " only (its profile's 'language')");
  return lang;
}

void PlanOptions::validate() const {
  tool.validate();
  require(stepover_mm > 0, "stepover_mm", stepover_mm, "must be > 0");
  require(
      stepover_mm < tool.diameter_mm, "stepover_mm", stepover_mm,
      "must be smaller than the finishing tool's cutting diameter " + detail::fmt(tool.diameter_mm) + " mm");
  require(chord_tol_mm >= 0, "chord_tol_mm", chord_tol_mm, "must be >= 0");
  require(reach_tol_mm > 0, "reach_tol_mm", reach_tol_mm, "must be > 0");
  require(output_step_mm > 0 && output_step_mm <= 0.1, "output_step_mm", output_step_mm,
          "must be in (0, 0.1]");
  require(stock.x_mm > 0 && std::isfinite(stock.x_mm), "stock x_mm", stock.x_mm, "must be > 0");
  require(stock.y_mm > 0 && std::isfinite(stock.y_mm), "stock y_mm", stock.y_mm, "must be > 0");
  require(stock.z_mm > 0 && std::isfinite(stock.z_mm), "stock z_mm", stock.z_mm, "must be > 0");
  require(stock.clamp_margin_mm >= 0 && std::isfinite(stock.clamp_margin_mm), "clamp_margin_mm",
          stock.clamp_margin_mm, "must be >= 0");
  require(stock.safe_clearance_mm > 0 && std::isfinite(stock.safe_clearance_mm), "safe_clearance_mm",
          stock.safe_clearance_mm, "must be > 0");
  require(std::isfinite(allowance_mm), "allowance_mm", allowance_mm, "must be finite");
  require(std::isfinite(chord_tol_mm) && std::isfinite(reach_tol_mm) && std::isfinite(max_dip_mm),
          "chord_tol_mm, reach_tol_mm and max_dip_mm must be finite");
  if (rough) {
    rough_tool.validate();
    require(rough_tool.kind == ToolKind::kFlat,
            "rough tool '" + rough_tool.spec() + "': must be a flat end mill (flat:<diameter mm>)");
    require(stepdown_mm > 0 && std::isfinite(stepdown_mm), "stepdown_mm", stepdown_mm, "must be > 0");
    require(allowance_mm >= 0, "allowance_mm", allowance_mm, "must be >= 0");
    require(rough_stepover_mm >= 0 && rough_stepover_mm < rough_tool.diameter_mm, "rough_stepover_mm",
            rough_stepover_mm, "must be in [0, rough tool diameter)");
  }
}

std::vector<Move> simplify(const std::vector<Move>& pts, double tol_mm) {
  if (pts.size() <= 2 || tol_mm <= 0) return pts;
  std::vector<Move> out;
  out.push_back(pts.front());
  std::size_t anchor = 0;
  // Greedy: extend the chord from the anchor as long as every skipped point stays within tol.
  std::size_t k = 2;
  while (k < pts.size()) {
    const Move& a = pts[anchor];
    const Move& b = pts[k];
    const double dx = b.x_mm - a.x_mm, dy = b.y_mm - a.y_mm, dz = b.z_mm - a.z_mm;
    const double len2 = dx * dx + dy * dy + dz * dz;
    bool ok = true;
    for (std::size_t m = anchor + 1; m < k && ok; ++m) {
      const Move& p = pts[m];
      const double px = p.x_mm - a.x_mm, py = p.y_mm - a.y_mm, pz = p.z_mm - a.z_mm;
      // Measured in plan (XY off the chord) and vertically (Z against the chord over the point), so
      // a dropped point is never more than tol above or below the move that replaces it.
      const double dxy2 = dx * dx + dy * dy;
      const double t = dxy2 > 0 ? std::clamp((px * dx + py * dy) / dxy2, 0.0, 1.0)
                                : (len2 > 0 ? std::clamp(pz / dz, 0.0, 1.0) : 0.0);
      const double ex = px - t * dx, ey = py - t * dy, ez = pz - t * dz;
      ok = ex * ex + ey * ey <= tol_mm * tol_mm && std::abs(ez) <= tol_mm;
    }
    if (!ok) {
      anchor = k - 1;
      out.push_back(pts[anchor]);
    }
    ++k;
  }
  out.push_back(pts.back());
  return out;
}

double estimate_seconds(const std::vector<Move>& moves, const Machine& m, const Move& from) {
  double t = 0;
  Move cur = from;
  for (const Move& mv : moves) {
    const double dx = mv.x_mm - cur.x_mm, dy = mv.y_mm - cur.y_mm, dz = mv.z_mm - cur.z_mm;
    const double dxy = std::hypot(dx, dy), len = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (mv.type == MoveType::kRapid) {
      t += std::max(dxy / m.rapid_xy_mm_per_s, std::abs(dz) / m.rapid_z_mm_per_s);
    } else {
      // The path feed F, each axis group limited by the machine's own maximum.
      t += std::max(
          {len / mv.feed_mm_per_s, dxy / m.feed_xy_mm_per_s.max, std::abs(dz) / m.feed_z_mm_per_s.max});
    }
    cur = mv;
  }
  return t;
}

namespace detail {

// Indices of the map's sample columns whose centres lie in [lo, hi] (may extend beyond the map).
std::pair<int, int> sample_span(double lo, double hi, double origin, double p) {
  return {static_cast<int>(std::ceil((lo - origin) / p - 0.5 - 1e-9)),
          static_cast<int>(std::floor((hi - origin) / p - 0.5 + 1e-9))};
}

std::vector<double> line_positions(double lo, double hi, double step) {
  // The count in double: an int of (hi - lo) / step overflowed for a tiny step and left no line.
  const double span = (hi - lo) / step;
  if (!(step > 0) || !std::isfinite(span) || span > kMaxLinesPerPass)
    throw Error(ErrorCode::kInvalidArgument,
                "lines every " + detail::fmt(step) + " mm across " + detail::fmt(hi - lo) +
                    " mm: more than " + detail::fmt(kMaxLinesPerPass) + " lines (use a larger step)");
  const long n = std::max(0L, static_cast<long>(std::floor(span + 1e-9)));
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(n) + 2);
  for (long k = 0; k <= n; ++k) v.push_back(lo + static_cast<double>(k) * step);
  if (hi - v.back() > 1e-9) v.push_back(hi);
  return v;
}

void require_machine_step(double step_mm, double resolution_mm, const std::string& name,
                          const std::string& step_name, const std::string& what) {
  require(step_mm >= resolution_mm * (1 - 1e-9), name, step_mm,
          what + " is below " + step_name + " of " + detail::fmt(resolution_mm) +
              " mm: the machine cannot place two " + (name == "stepdown_mm" ? "layers" : "lines") +
              " closer than that");
}

void require_toolpoints(double estimate, const std::string& name, double value, const std::string& what) {
  if (estimate <= kMaxPlanToolpoints) return;
  std::ostringstream o;
  o.precision(3);
  o << what << " needs about " << estimate << " toolpoints, more than the planner's limit of "
    << kMaxPlanToolpoints << " (docs/conventions.md, Work limits); make it larger";
  require(false, name, value, o.str());
}

// Where the straight move a -> b passes more than tol_mm below the exact tip height between them (a
// tip height that falls off a cliff between two neighbouring grid points: past a wall taller than
// the tool's cutting profile the wall leaves the tool's radius at once, and the rim of a straight
// move would cut into it), a step: across at the higher of the two heights, then straight down (or
// up first, then across). Between two neighbouring grid points the tip height stays below the
// higher end but at a peak, which the grid cannot hold either.
Move step_corner(const Move& a, const Move& b) {
  Move corner = a.z_mm >= b.z_mm ? b : a;
  corner.z_mm = std::max(a.z_mm, b.z_mm);
  corner.feed_mm_per_s = b.feed_mm_per_s;
  return corner;
}

// The steepest the tip height can change along a line without a cliff: the tool profile's slope
// short of its rim (a V-bit's cone, a ball near its equator; 0 for a flat end).
double profile_slope(const Tool& t) {
  const double R = t.radius_mm();
  return (t.profile_mm(0.995 * R) - t.profile_mm(0.985 * R)) / (0.01 * R);
}

// A cliff can fall between any two samples of a segment, so a height difference larger than the
// tool's profile allows (profile_slope) over its length in XY, plus tol_mm, is one.
bool is_cliff(const Tool& tool, const Move& a, const Move& b, double tol_mm) {
  return std::abs(b.z_mm - a.z_mm) >
         profile_slope(tool) * std::hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm) + tol_mm;
}

// Inserts a step into a dense line of toolpoints where neighbours' heights differ by more than the
// tool's profile allows (the only pairs that can hold a cliff).
std::vector<Move> step_cliffs(const DropCutter& dc, const std::vector<Move>& pts, double tol_mm) {
  std::vector<Move> out;
  out.reserve(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    out.push_back(pts[k]);
    if (k + 1 == pts.size()) break;
    if (is_cliff(dc.tool(), pts[k], pts[k + 1], tol_mm)) out.push_back(step_corner(pts[k], pts[k + 1]));
  }
  return out;
}

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

// ---------------------------------------------------------------------------------------------
// The phases of plan_toolpath.

// The map the drop-cutter works on: between samples a tool sinks below the sampled level by its
// profile at the nearest sample (up to p / sqrt(2) away), so a map too coarse for the tool is
// resampled (the triangulated surface through its samples) until that is at most max_dip_mm. The
// finishing raster's size is checked first, before any of it is computed: lines across, toolpoints
// along (every planning pixel / ceil(pixel / 0.01 mm)), in each raster direction.
HeightMap planning_map(const HeightMap& design, const PlanOptions& opt) {
  int n = 1;
  while (opt.tool.profile_mm(design.pixel_mm / n / std::sqrt(2.0)) > opt.max_dip_mm && n < 64) ++n;
  const double pp = design.pixel_mm / n;
  const double along_step = pp / std::max(1.0, std::ceil(pp / 0.01 - 1e-9));
  const double w = design.width_mm() + opt.tool.diameter_mm, h = design.height_mm() + opt.tool.diameter_mm;
  double points = 0;
  if (opt.raster != Raster::kY) points += (h / opt.stepover_mm + 2) * (w / along_step + 1);
  if (opt.raster != Raster::kX) points += (w / opt.stepover_mm + 2) * (h / along_step + 1);
  require_toolpoints(
      points, "stepover_mm", opt.stepover_mm,
      "the finishing raster over " + detail::fmt(w) + " x " + detail::fmt(h) + " mm at this step-over");
  if (n > 1 && design.nx >= 2 && design.ny >= 2) return refine_triangulated(design, n);
  return design;
}

// The roughing step-over: rough_stepover_mm, or 40 % of the rough tool's diameter.
double rough_stepover_mm(const PlanOptions& opt) {
  return opt.rough_stepover_mm > 0 ? opt.rough_stepover_mm : 0.4 * opt.rough_tool.diameter_mm;
}

// Steps the machine can make: no two lines or layers closer than its coordinate step (and the
// output's, when the file's language is coarser than the machine).
void check_steps(const Machine& machine, const PlanOptions& opt) {
  const double resolution_mm = std::max(machine.coordinate_step_mm, opt.output_step_mm);
  const std::string step_name = machine.coordinate_step_mm >= opt.output_step_mm
                                    ? machine.name + "'s coordinate step"
                                    : "the output's coordinate step";
  require_machine_step(opt.stepover_mm, resolution_mm, "stepover_mm", step_name, "the finishing step-over");
  if (opt.rough) {
    require_machine_step(rough_stepover_mm(opt), resolution_mm, "rough_stepover_mm", step_name,
                         opt.rough_stepover_mm > 0
                             ? "the roughing step-over"
                             : "the roughing step-over (40 % of rough tool " + opt.rough_tool.spec() + ")");
    require_machine_step(opt.stepdown_mm, resolution_mm, "stepdown_mm", step_name, "the roughing step-down");
  }
}

// Feeds and spindle within the machine's limits.
void check_feeds(const Machine& machine, const Tool& t, const std::string& role) {
  if (!machine.feed_xy_mm_per_s.contains(t.feed_mm_per_s))
    throw Error(ErrorCode::kInvalidArgument, role + " feed " + fmt(t.feed_mm_per_s) + " mm/s is outside " +
                                                 machine.name + "'s XY feed range [" +
                                                 fmt(machine.feed_xy_mm_per_s.min) + ", " +
                                                 fmt(machine.feed_xy_mm_per_s.max) + "] mm/s");
  if (!machine.feed_z_mm_per_s.contains(t.plunge_mm_per_s))
    throw Error(ErrorCode::kInvalidArgument, role + " plunge feed " + fmt(t.plunge_mm_per_s) +
                                                 " mm/s is outside " + machine.name + "'s Z feed range");
  if (!machine.spindle_rpm.contains(t.spindle_rpm))
    throw Error(ErrorCode::kInvalidArgument, role + " spindle " + fmt(t.spindle_rpm) + " rpm is outside " +
                                                 machine.name + "'s range [" + fmt(machine.spindle_rpm.min) +
                                                 ", " + fmt(machine.spindle_rpm.max) + "] rpm");
}

// The stock against the design and the machine: Z (the surface, and the job up to safe Z, within
// the Z travel; the surface within the stock), the footprint (design + 4 tool radii + the clamping
// margins, within the work area), and a V-bit's cone against the depth it must cut.
void check_stock(const Job& job, const Machine& machine, const PlanOptions& opt) {
  const Tool& tool = opt.tool;
  const double z_bottom = job.z_bottom_mm, design_h = job.zmax_mm - z_bottom;
  if (design_h > machine.z_travel_mm)
    throw Error(ErrorCode::kInvalidArgument, "the surface is " + fmt(design_h) + " mm tall (z " +
                                                 fmt(z_bottom) + " to " + fmt(job.zmax_mm) +
                                                 " mm), more than " + machine.name + "'s Z travel of " +
                                                 fmt(machine.z_travel_mm) + " mm");
  if (job.zmax_mm > job.z_top_mm + 1e-9)
    throw Error(ErrorCode::kInvalidArgument, "stock smaller than the lens: stock z = " + fmt(opt.stock.z_mm) +
                                                 " mm but the surface is " + fmt(design_h) + " mm tall");
  if (job.safe_z_mm - job.zmin_mm > machine.z_travel_mm)
    throw Error(ErrorCode::kInvalidArgument,
                "the job needs " + fmt(job.safe_z_mm - job.zmin_mm) +
                    " mm of Z (stock top + safe clearance down to the floor), more than " + machine.name +
                    "'s Z travel of " + fmt(machine.z_travel_mm) + " mm");
  const HeightMap& design = job.design;
  const double R_max = std::max(tool.radius_mm(), opt.rough ? opt.rough_tool.radius_mm() : 0.0);
  const double need_x = design.width_mm() + 4 * R_max + 2 * opt.stock.clamp_margin_mm;
  const double need_y = design.height_mm() + 4 * R_max + 2 * opt.stock.clamp_margin_mm;
  if (opt.stock.x_mm < need_x - 1e-9 || opt.stock.y_mm < need_y - 1e-9)
    throw Error(ErrorCode::kInvalidArgument,
                "stock smaller than the lens: stock " + fmt(opt.stock.x_mm) + " x " + fmt(opt.stock.y_mm) +
                    " mm, but the design (" + fmt(design.width_mm()) + " x " + fmt(design.height_mm()) +
                    " mm) plus the tool's clearance (4 x tool radius " + fmt(R_max) +
                    " mm) and the clamping margins (2 x " + fmt(opt.stock.clamp_margin_mm) + " mm) needs " +
                    fmt(need_x) + " x " + fmt(need_y) + " mm");
  if (opt.stock.x_mm > machine.work_x_mm || opt.stock.y_mm > machine.work_y_mm)
    throw Error(ErrorCode::kInvalidArgument, "stock " + fmt(opt.stock.x_mm) + " x " + fmt(opt.stock.y_mm) +
                                                 " mm does not fit " + machine.name + "'s work area " +
                                                 fmt(machine.work_x_mm) + " x " + fmt(machine.work_y_mm) +
                                                 " mm");
  if (tool.kind == ToolKind::kVBit) {
    const double depth = opt.rough ? opt.stepdown_mm + opt.allowance_mm : job.z_top_mm - job.zmin_mm;
    if (depth > tool.cutting_length_mm())
      throw Error(ErrorCode::kInvalidArgument,
                  "the V-bit's cone is " + fmt(tool.cutting_length_mm()) + " mm long but must cut up to " +
                      fmt(depth) + " mm deep" +
                      (opt.rough ? " (step-down + allowance); use a smaller step-down"
                                 : "; rough first (--rough-tool flat:<mm>)"));
  }
}

// How far the roughing's rows reach beyond the design footprint: everything the finishing tool
// reaches (its centres go R beyond the map, its radius R further, and a sample more); the outermost
// rows stand off the map by more than the allowance-offset tool's radius, so that they go down to
// the floor.
double roughing_extension_mm(const Job& job, const PlanOptions& opt) {
  const double Rr = opt.rough_tool.radius_mm(), p = job.design.pixel_mm;
  return std::max({Rr, 2 * opt.tool.radius_mm() - Rr + p, Rr + opt.allowance_mm + p});
}

// The roughing's size before any of it is computed: layers x rows x toolpoints per row (about one
// per map pixel), over the region the roughing clears (roughing_region, without the clamp band).
void check_roughing_size(const Job& job, const PlanOptions& opt) {
  const HeightMap& design = job.design;
  const double ext = roughing_extension_mm(job, opt);
  const double layers =
      std::ceil(std::max(0.0, job.z_top_mm - job.zmin_mm - opt.allowance_mm) / opt.stepdown_mm);
  const double rows = std::min(opt.stock.y_mm, design.height_mm() + 2 * ext) / rough_stepover_mm(opt) + 2;
  const double per_row =
      std::min(opt.stock.x_mm, design.width_mm() + 2 * ext) / std::max(design.pixel_mm, opt.output_step_mm) +
      1;
  require_toolpoints(layers * rows * per_row, "stepdown_mm", opt.stepdown_mm,
                     "the roughing (" + detail::fmt(layers) + " layers of " + detail::fmt(std::floor(rows)) +
                         " rows at this step-down and the rough tool's step-over)");
}

Job check_job(const HeightMap& design, const Machine& machine, const PlanOptions& opt) {
  design.validate();
  opt.validate();
  check_steps(machine, opt);
  Job job;
  job.design = planning_map(design, opt);
  const HeightMap& map = job.design;
  const auto [zmin, zmax] = map.z_range();
  job.zmin_mm = zmin, job.zmax_mm = zmax;
  require(opt.tool.radius_mm() >= map.pixel_mm, "tool radius (mm)", opt.tool.radius_mm(),
          "must be at least the height map's pixel " + fmt(map.pixel_mm) + " mm (use a finer map)");
  check_feeds(machine, opt.tool, "finishing tool");
  if (opt.rough) check_feeds(machine, opt.rough_tool, "roughing tool");
  // Stock bottom at z = min(0, zmin), footprint centred on the design's.
  job.z_bottom_mm = std::min(0.0, job.zmin_mm);
  job.z_top_mm = job.z_bottom_mm + opt.stock.z_mm;
  job.safe_z_mm = job.z_top_mm + opt.stock.safe_clearance_mm;
  job.footprint = {map.origin_x_mm, map.origin_x_mm + map.width_mm(), map.origin_y_mm,
                   map.origin_y_mm + map.height_mm()};
  job.centre_x_mm = 0.5 * (job.footprint.x0 + job.footprint.x1);
  job.centre_y_mm = 0.5 * (job.footprint.y0 + job.footprint.y1);
  job.stock_x0_mm = job.centre_x_mm - 0.5 * opt.stock.x_mm;
  job.stock_y0_mm = job.centre_y_mm - 0.5 * opt.stock.y_mm;
  check_stock(job, machine, opt);
  if (opt.rough) check_roughing_size(job, opt);
  return job;
}

Setup make_setup(const Job& job, const PlanOptions& opt) {
  Setup su;
  su.origin = opt.origin;
  su.stock = opt.stock;
  su.stock_x0_mm = job.stock_x0_mm;
  su.stock_y0_mm = job.stock_y0_mm;
  su.safe_z_mm = job.safe_z_mm;
  switch (opt.origin) {
    case Origin::kModel: break;
    case Origin::kStockCorner:
      su.offset_x_mm = job.stock_x0_mm, su.offset_y_mm = job.stock_y0_mm, su.offset_z_mm = job.z_top_mm;
      break;
    case Origin::kStockCentre:
      su.offset_x_mm = job.centre_x_mm, su.offset_y_mm = job.centre_y_mm, su.offset_z_mm = job.z_top_mm;
      break;
  }
  return su;
}

// The tool-centre region the roughing clears: the design footprint grown by roughing_extension_mm,
// within the stock less the clamping band (a V-bit meeting uncut stock there would bury its shank).
Region roughing_region(const Job& job, const PlanOptions& opt) {
  const double Rr = opt.rough_tool.radius_mm(), ext = roughing_extension_mm(job, opt);
  const double mx = job.stock_x0_mm + opt.stock.clamp_margin_mm + Rr;
  const double my = job.stock_y0_mm + opt.stock.clamp_margin_mm + Rr;
  const double Mx = job.stock_x0_mm + opt.stock.x_mm - opt.stock.clamp_margin_mm - Rr;
  const double My = job.stock_y0_mm + opt.stock.y_mm - opt.stock.clamp_margin_mm - Rr;
  const Region& f = job.footprint;
  return {std::max(mx, f.x0 - ext), std::min(Mx, f.x1 + ext), std::max(my, f.y0 - ext),
          std::min(My, f.y1 + ext)};
}

// Toolpoints, time (from the stock corner at safe Z), bounds in the output frame.
void summarize(Plan& plan) {
  PlanSummary& sm = plan.summary;
  const Setup& su = plan.setup;
  Move cur{MoveType::kRapid, su.stock_x0_mm, su.stock_y0_mm, su.safe_z_mm, 0};
  bool have = false;
  for (const auto& op : plan.operations) {
    sm.estimated_minutes += estimate_seconds(op.moves, plan.machine, cur) / 60.0;
    for (const auto& mv : op.moves) {
      if (mv.type == MoveType::kFeed) ++sm.toolpoints;
      const double x = mv.x_mm - su.offset_x_mm, y = mv.y_mm - su.offset_y_mm, z = mv.z_mm - su.offset_z_mm;
      Bounds& bd = sm.bounds_mm;
      if (!have) {
        bd = {x, x, y, y, z, z};
        have = true;
      }
      bd.x_min = std::min(bd.x_min, x), bd.x_max = std::max(bd.x_max, x);
      bd.y_min = std::min(bd.y_min, y), bd.y_max = std::max(bd.y_max, y);
      bd.z_min = std::min(bd.z_min, z), bd.z_max = std::max(bd.z_max, z);
    }
    if (!op.moves.empty()) cur = op.moves.back();
  }
}

}  // namespace detail

using namespace detail;

// The job's steps, in order: the checks (nothing is computed that a check would refuse), the
// set-up, the finishing tool's reach (a feature it cannot get into is refused before any cutting
// is planned), the roughing, the finishing, the summary.
Plan plan_toolpath(const HeightMap& design, const Machine& machine, const PlanOptions& opt) {
  const Job job = check_job(design, machine, opt);
  Plan plan;
  plan.job = opt.job;
  plan.machine = machine;
  plan.setup = make_setup(job, opt);
  const Snap snap{opt.output_step_mm, plan.setup.offset_x_mm, plan.setup.offset_y_mm};
  const FinishingReach reach(job, opt);
  plan.summary.unreached_mm = reach.unreached.max_mm;
  plan.summary.planning_pixel_mm = job.design.pixel_mm;
  plan.summary.scallop_mm = opt.tool.scallop_height_mm(opt.stepover_mm);
  ShankGuard guard;  // filled by the roughing for a V-bit (roughing.cpp)
  if (opt.rough)
    plan.operations.push_back(plan_roughing(job.design, opt, snap, roughing_region(job, opt), job.z_top_mm,
                                            job.zmin_mm, job.safe_z_mm, plan.summary, &guard));
  plan.operations.push_back(plan_finishing(job, reach, opt, snap, guard, plan.summary));
  summarize(plan);
  return plan;
}

}  // namespace appfab::cam
