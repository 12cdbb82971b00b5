#include "appfab/cam/toolpath.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "appfab/cam/cusp_fill.h"
#include "appfab/cam/dropcutter.h"
#include "appfab/cam/surface.h"
#include "appfab/core/error.h"
#include "appfab/core/progress.h"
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

namespace {
std::string mm(double v) {  // 6 significant digits, as a user writes a length
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}
}  // namespace

void PlanOptions::validate() const {
  tool.validate();
  require(stepover_mm > 0, "stepover_mm", stepover_mm, "must be > 0");
  require(stepover_mm < tool.diameter_mm, "stepover_mm", stepover_mm,
          "must be smaller than the finishing tool's cutting diameter " + mm(tool.diameter_mm) + " mm");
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
    throw Error(ErrorCode::kInvalidArgument, "lines every " + mm(step) + " mm across " + mm(hi - lo) +
                                                 " mm: more than " + mm(kMaxLinesPerPass) +
                                                 " lines (use a larger step)");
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
          what + " is below " + step_name + " of " + mm(resolution_mm) +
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

// Largest amount by which the chords of `kept` pass below the exact points `all` (a gouge of the
// simplification); both are in path order along one line.
double chord_gouge(const std::vector<Move>& all, const std::vector<Move>& kept) {
  double worst = 0;
  std::size_t s = 0;
  for (std::size_t k = 0; k + 1 < kept.size(); ++k) {
    const Move& a = kept[k];
    const Move& b = kept[k + 1];
    const double dx = b.x_mm - a.x_mm, dy = b.y_mm - a.y_mm;
    const double len2 = dx * dx + dy * dy;
    // kept is a subsequence of all: b is found by its position (a step has two points at one XY).
    while (s < all.size() && !(all[s].x_mm == b.x_mm && all[s].y_mm == b.y_mm && all[s].z_mm == b.z_mm)) {
      const Move& p = all[s];
      const double t =
          len2 > 0 ? std::clamp(((p.x_mm - a.x_mm) * dx + (p.y_mm - a.y_mm) * dy) / len2, 0.0, 1.0) : 0;
      worst = std::max(worst, p.z_mm - (a.z_mm + t * (b.z_mm - a.z_mm)));
      ++s;
    }
  }
  return worst;
}

// Where the straight move a -> b passes more than tol_mm below the exact tip height between them (a
// tip height that falls off a cliff between two neighbouring grid points: past a wall taller than
// the tool's cutting profile the wall leaves the tool's radius at once, and the rim of a straight
// move would cut into it), appends a step: across at the higher of the two heights, then straight
// down (or up first, then across). Between two neighbouring grid points the tip height stays
// below the higher end but at a peak, which the grid cannot hold either.
// A cliff can fall between any two samples of the segment, so a height difference larger than the
// tool's profile allows (profile_slope) steps without looking further.
double profile_slope(const Tool& t);
Move step_corner(const Move& a, const Move& b) {
  Move corner = a.z_mm >= b.z_mm ? b : a;
  corner.z_mm = std::max(a.z_mm, b.z_mm);
  corner.feed_mm_per_s = b.feed_mm_per_s;
  return corner;
}
void step_if_below(const DropCutter& dc, const Move& a, const Move& b, double tol_mm,
                   std::vector<Move>& out) {
  const double len = std::hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm);
  if (std::abs(b.z_mm - a.z_mm) <= profile_slope(dc.tool()) * len + tol_mm) {
    double err = 0;
    for (double t : {0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875})
      err = std::max(err, dc.tip_at(a.x_mm + t * (b.x_mm - a.x_mm), a.y_mm + t * (b.y_mm - a.y_mm)) -
                              (a.z_mm + t * (b.z_mm - a.z_mm)));
    if (err <= tol_mm) return;
  }
  out.push_back(step_corner(a, b));
}

// The steepest the tip height can change along a line without a cliff: the tool profile's slope
// short of its rim (a V-bit's cone, a ball near its equator; 0 for a flat end).
double profile_slope(const Tool& t) {
  const double R = t.radius_mm();
  return (t.profile_mm(0.995 * R) - t.profile_mm(0.985 * R)) / (0.01 * R);
}

// Inserts the steps of step_if_below into a dense line of toolpoints where neighbours' heights
// differ by more than the tool's profile allows (the only pairs that can hold a cliff).
std::vector<Move> step_cliffs(const DropCutter& dc, const std::vector<Move>& pts, double tol_mm) {
  const double slope = profile_slope(dc.tool());
  std::vector<Move> out;
  out.reserve(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    out.push_back(pts[k]);
    if (k + 1 == pts.size()) break;
    const Move &a = pts[k], &b = pts[k + 1];
    if (std::abs(b.z_mm - a.z_mm) > slope * std::hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm) + tol_mm)
      out.push_back(step_corner(a, b));
  }
  return out;
}

// The exact tip height along a line is the upper envelope of one bump per sample (z - profile(r),
// concave), so it bends sharply where a sample enters or leaves the tip flat (slope 0 to the flank's
// k): a straight move between toolpoints an output step h apart passes up to k h / 4 below such a
// crest (0.0093 mm for a 30-degree V-bit at 0.01 mm; with the simplification's tolerance the full
// lens showed 0.0101 mm), and the neighbours cannot tell. Every segment is checked against the exact
// tip at its quarter points; where its chord passes more than tol_mm below one, both ends are raised
// by the shortfall (raising a point never gouges; the segment before it only rises too). What is
// left between quarter points is at most k h / 16.
// fixed_first: the first point is already cut (a link from the previous pass): only the second
// point of the first segment is raised, by enough to lift the chord at every quarter point.
void lift_chords(const DropCutter& dc, std::vector<Move>& pts, double tol_mm, bool fixed_first = false) {
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    Move &a = pts[k], &b = pts[k + 1];
    if (a.x_mm == b.x_mm && a.y_mm == b.y_mm) continue;
    double short_mm = 0, b_only_mm = 0;
    for (double t : {0.25, 0.5, 0.75}) {
      const double sh = dc.tip_at(a.x_mm + t * (b.x_mm - a.x_mm), a.y_mm + t * (b.y_mm - a.y_mm)) -
                        (a.z_mm + t * (b.z_mm - a.z_mm));
      short_mm = std::max(short_mm, sh);
      b_only_mm = std::max(b_only_mm, sh / t);
    }
    if (short_mm <= tol_mm) continue;
    if (k == 0 && fixed_first)
      b.z_mm += b_only_mm;
    else
      a.z_mm += short_mm, b.z_mm += short_mm;
  }
}

// Adaptive drop-cutter sampling. On a sampled surface the exact tip height between two toolpoints
// is not linear: a V-bit's tip flat or a ball rides on one sample while it moves away from it, so a
// straight move between toolpoints on a wall would pass below the tip height in between and cut
// into the samples beside the line. Every segment is checked against the exact drop-cutter at its
// quarter points; the worst one beyond tol_mm is inserted (recursively, up to 8 levels) until the chord is
// within tol_mm of it; where no point fits between two on the output grid, a step (see below).
void subdivide(const DropCutter& dc, const Snap& snap, const Move& a, const Move& b, double tol_mm, int depth,
               std::vector<Move>& out) {
  Move best = a;
  double worst = tol_mm;
  bool on_grid = false;                 // an interior point on the output grid exists
  for (double t : {0.25, 0.5, 0.75}) {  // the tip height can peak anywhere between the two
    Move m = a;
    m.x_mm = snap.x(a.x_mm + t * (b.x_mm - a.x_mm)), m.y_mm = snap.y(a.y_mm + t * (b.y_mm - a.y_mm));
    if ((m.x_mm == a.x_mm && m.y_mm == a.y_mm) || (m.x_mm == b.x_mm && m.y_mm == b.y_mm)) continue;
    on_grid = true;
    m.z_mm = dc.tip_at(m.x_mm, m.y_mm);
    const double dx = b.x_mm - a.x_mm, dy = b.y_mm - a.y_mm, len2 = dx * dx + dy * dy;
    const double tt = len2 > 0 ? ((m.x_mm - a.x_mm) * dx + (m.y_mm - a.y_mm) * dy) / len2 : t;
    const double err = m.z_mm - (a.z_mm + tt * (b.z_mm - a.z_mm));
    if (err > worst) worst = err, best = m;
  }
  if (!on_grid || depth == 0) {
    step_if_below(dc, a, b, tol_mm, out);
    return;
  }
  if (worst <= tol_mm) {
    // The points tried may lie off the segment (snapped to the output grid beside it) and miss a
    // cliff between a and b: a height difference the profile's slope cannot give still steps.
    const double len = std::hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm);
    if (std::abs(b.z_mm - a.z_mm) > profile_slope(dc.tool()) * len + tol_mm) out.push_back(step_corner(a, b));
    return;
  }
  subdivide(dc, snap, a, best, tol_mm, depth - 1, out);
  out.push_back(best);
  subdivide(dc, snap, best, b, tol_mm, depth - 1, out);
}

std::vector<Move> refine(const DropCutter& dc, const Snap& snap, const std::vector<Move>& pts,
                         double tol_mm) {
  if (pts.size() < 2) return pts;
  std::vector<Move> out;
  out.reserve(pts.size());
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    out.push_back(pts[k]);
    subdivide(dc, snap, pts[k], pts[k + 1], tol_mm, 8, out);
  }
  out.push_back(pts.back());
  return out;
}

struct Residual {
  double max_mm = 0, x_mm = 0, y_mm = 0;
};

// The largest env - design of the reachable envelope (cusp_fill.h) over the map, and where.
Residual reach_residual(const DropCutter& dc, const ReachEnvelope& re) {
  const HeightMap& m = dc.map();
  Residual res;
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) {
      const double d = re.env[static_cast<std::size_t>(j) * m.nx + i] - m.at(i, j);
      if (d > res.max_mm) res = {d, m.x_mm(i), m.y_mm(j)};
    }
  return res;
}

// One finishing line at `c` (y of a line along X, x of one along Y) over the map's columns (rows)
// k0..k1, centres up to u_end: toolpoints every pixel / n_sub along the line (fast drop-cutter
// lines, each shifted), placed on the output grid: dense enough that the straight moves between
// them stay within a few micrometres of the exact tip height (a tip flat or ball riding over one
// sample makes the tip height non-linear between samples). Also the unshifted-grid tips for the
// cusp estimate (cusp_fill.h).
struct LinePoints {
  std::vector<Move> pts;
  RasterLine est;
};
LinePoints raster_points(const DropCutter& dc, const Snap& snap, bool along_x, double c, int k0, int k1,
                         double u_end, double output_step_mm) {
  const HeightMap& design = dc.map();
  const Tool& tool = dc.tool();
  const double p = design.pixel_mm;
  const int n_sub = std::max(1, static_cast<int>(std::ceil(p / 0.01 - 1e-9)));
  const double u0 = along_x ? design.x_mm(k0) : design.y_mm(k0);
  const double s0 = (along_x ? snap.x(u0) : snap.y(u0)) - u0;
  std::vector<std::vector<double>> zq(static_cast<std::size_t>(n_sub));
  std::vector<double> shift(static_cast<std::size_t>(n_sub));
  for (int q = 0; q < n_sub; ++q) {
    double sh = s0 + std::round(q * p / n_sub / output_step_mm) * output_step_mm;
    if (sh >= p) sh -= p;  // stays inside (-p, p)
    shift[static_cast<std::size_t>(q)] = sh;
    zq[static_cast<std::size_t>(q)] = along_x ? dc.line_x(c, k0, k1, sh) : dc.line_y(c, k0, k1, sh);
  }
  LinePoints lp;
  lp.est.across_mm = c, lp.est.k0 = k0, lp.est.shift_mm = shift[0];
  for (int k = k0; k <= k1; ++k) {
    const double u = (along_x ? design.x_mm(k) : design.y_mm(k)) + shift[0];
    if (u > u_end + 1e-9) break;
    lp.est.tip_mm.push_back(static_cast<float>(zq[0][static_cast<std::size_t>(k - k0)]));
  }
  std::vector<Move>& pts = lp.pts;
  pts.reserve(zq[0].size() * static_cast<std::size_t>(n_sub));
  for (int k = k0; k <= k1; ++k)
    for (int q = 0; q < n_sub; ++q) {
      const double u = (along_x ? design.x_mm(k) : design.y_mm(k)) + shift[static_cast<std::size_t>(q)];
      if (u > u_end + 1e-9) continue;  // the boundary: centres stay in the region
      const double z = zq[static_cast<std::size_t>(q)][static_cast<std::size_t>(k - k0)];
      Move mv = along_x ? Move{MoveType::kFeed, u, c, z, tool.feed_mm_per_s}
                        : Move{MoveType::kFeed, c, u, z, tool.feed_mm_per_s};
      snap.apply(dc, mv);
      if (pts.empty() || (pts.back().x_mm < mv.x_mm - 1e-12 || pts.back().y_mm < mv.y_mm - 1e-12)) {
        // Snapping can send two neighbours to one grid point and skip the next (a tie at half an
        // output step: with p = 0.04735 mm and RML's 0.01 mm, every 66 pixels), leaving a move
        // twice as long across which the tip height may bend: the point between is put back.
        const double gap =
            pts.empty() ? 0 : (along_x ? mv.x_mm - pts.back().x_mm : mv.y_mm - pts.back().y_mm);
        if (gap > 1.5 * std::max(output_step_mm, p / n_sub)) {
          Move mid = pts.back();
          if (along_x)
            mid.x_mm = snap.x(mid.x_mm + 0.5 * gap);
          else
            mid.y_mm = snap.y(mid.y_mm + 0.5 * gap);
          mid.z_mm = dc.tip_at(mid.x_mm, mid.y_mm);
          pts.push_back(mid);
        }
        pts.push_back(mv);
      }
    }
  return lp;
}

// Lifts a line's toolpoints, and the tip estimate the cusp fill reads, to the shank guard's lowest
// allowed tips (no stock above the V-bit's cone within its radius; nothing when the guard is empty).
void guard_line(const ShankGuard& g, const HeightMap& d, bool along_x, LinePoints& lp) {
  if (g.empty()) return;
  g.raise(lp.pts);
  for (std::size_t q = 0; q < lp.est.tip_mm.size(); ++q) {
    const int k = lp.est.k0 + static_cast<int>(q);
    const double u = (along_x ? d.x_mm(k) : d.y_mm(k)) + lp.est.shift_mm;
    const double x = along_x ? u : lp.est.across_mm, y = along_x ? lp.est.across_mm : u;
    lp.est.tip_mm[q] = static_cast<float>(g.at(x, y, lp.est.tip_mm[q]));
  }
}

// A drop-cutter path from `from` (the last move) to `to`, in XY first along X, then along Y (each
// leg on an output-grid line, where refine's points lie on the move: a diagonal between two grid
// points has none), points every half pixel, refined and simplified, cut after `from`; returns the
// chord gouge of its simplification. Between the ends of two neighbouring zig-zag lines it is the
// straight path across.
double cut_link(const DropCutter& dc, const Snap& snap, const Move& from, const Move& to, double chord_tol_mm,
                Builder& b, PlanSummary& sm, const ShankGuard& guard) {
  const Tool& tool = dc.tool();
  std::vector<Move> path{from};
  const auto leg = [&](double x0, double y0, double x1, double y1) {
    const int n =
        std::max(1, static_cast<int>(std::ceil(std::hypot(x1 - x0, y1 - y0) / (0.5 * dc.map().pixel_mm))));
    for (int s = 1; s < n; ++s) {
      const double x = x0 + (x1 - x0) * s / n, y = y0 + (y1 - y0) * s / n;
      path.push_back({MoveType::kFeed, x, y, dc.tip_at(x, y), tool.feed_mm_per_s});
    }
  };
  if (to.x_mm != from.x_mm && to.y_mm != from.y_mm) {
    leg(from.x_mm, from.y_mm, to.x_mm, from.y_mm);
    path.push_back({MoveType::kFeed, to.x_mm, from.y_mm, dc.tip_at(to.x_mm, from.y_mm), tool.feed_mm_per_s});
    leg(to.x_mm, from.y_mm, to.x_mm, to.y_mm);
  } else {
    leg(from.x_mm, from.y_mm, to.x_mm, to.y_mm);
  }
  path.push_back(to);
  for (std::size_t q = 1; q < path.size(); ++q) snap.apply(dc, path[q]);
  path = refine(dc, snap, path, 0.5 * chord_tol_mm);
  if (!guard.empty()) guard.raise(path);
  lift_chords(dc, path, 0.5 * chord_tol_mm, true);
  sm.points_before_simplify += static_cast<long>(path.size());
  const auto kept = simplify(path, chord_tol_mm);
  b.pass(std::vector<Move>(kept.begin() + 1, kept.end()), tool, true);
  return chord_gouge(path, kept);
}

// Cusp fill (cusp_fill.h): segments of extra lines along the last raster direction where the lines
// leave more than the scallop above the reachable envelope, each cut as a pass of its own (retract,
// rapid, plunge), in up to 4 rounds (a round's segments join the estimate before the next round).
// Returns the largest chord gouge of their simplification.
double cut_cusp_fills(CuspEstimate& cusps, const DropCutter& dc, const Snap& snap, bool along_x,
                      const Region& reg, const PlanOptions& opt, Builder& b, PlanSummary& sm,
                      const ShankGuard& guard) {
  const HeightMap& d = dc.map();
  const double p = d.pixel_mm, origin_u = along_x ? d.origin_x_mm : d.origin_y_mm;
  const double u_end = along_x ? reg.x1 : reg.y1;
  const auto [k_lo, k_hi] = sample_span(along_x ? reg.x0 : reg.y0, u_end, origin_u, p);
  const auto snap_across = [&](double v) { return along_x ? snap.y(v) : snap.x(v); };
  constexpr double kLinkMm = 5.0;
  double gouge = 0;
  for (int round = 0; round < 4; ++round) {
    const auto segs = cusps.fills(along_x, sm.scallop_mm, snap_across);
    if (segs.empty()) break;
    std::vector<std::vector<Move>> lines;
    for (const FillSegment& s : segs) {
      auto [ka, kb] = sample_span(s.u0_mm, s.u1_mm, origin_u, p);
      ka = std::max(ka, k_lo), kb = std::min(kb, k_hi);
      if (kb < ka) continue;
      LinePoints lp = raster_points(dc, snap, along_x, s.across_mm, ka, kb, u_end, opt.output_step_mm);
      if (lp.pts.empty()) continue;
      guard_line(guard, d, along_x, lp);
      cusps.add(along_x, lp.est);
      lift_chords(dc, lp.pts, 0.5 * opt.chord_tol_mm);
      lines.push_back(step_cliffs(dc, lp.pts, 0.5 * opt.chord_tol_mm));
    }
    // Nearest segment next, from its nearer end; linked along the surface when it starts within
    // link_mm of where the tool is (a retract and plunge costs more), else a pass of its own.
    std::vector<bool> done(lines.size(), false);
    for (std::size_t n = 0; n < lines.size(); ++n) {
      const bool have = !b.empty() && b.last().type == MoveType::kFeed;
      std::size_t best = 0;
      bool flip = false;
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t q = 0; q < lines.size() && have; ++q) {
        if (done[q]) continue;
        const double d0 =
            std::hypot(lines[q].front().x_mm - b.last().x_mm, lines[q].front().y_mm - b.last().y_mm);
        const double d1 =
            std::hypot(lines[q].back().x_mm - b.last().x_mm, lines[q].back().y_mm - b.last().y_mm);
        if (std::min(d0, d1) < best_d) best_d = std::min(d0, d1), best = q, flip = d1 < d0;
      }
      if (!have) best = n;  // none cut yet: in order
      while (done[best]) ++best;
      done[best] = true;
      std::vector<Move>& pts = lines[best];
      if (flip) std::reverse(pts.begin(), pts.end());
      ++sm.cusp_fill_segments;
      const bool link = have && best_d <= kLinkMm;
      if (link)
        gouge = std::max(gouge, cut_link(dc, snap, b.last(), pts.front(), opt.chord_tol_mm, b, sm, guard));
      sm.points_before_simplify += static_cast<long>(pts.size());
      const auto kept = simplify(pts, opt.chord_tol_mm);
      gouge = std::max(gouge, chord_gouge(pts, kept));
      b.pass(link ? std::vector<Move>(kept.begin() + 1, kept.end()) : kept, dc.tool(), link);
    }
  }
  b.retract();
  sm.cusp_excess_mm = cusps.max_excess_mm();
  return gouge;
}

// The longest move between neighbouring toolpoints before simplification: links and their refinement
// at half a pixel plus the output grid's snapping (cut_link), raster lines at pixel / n_sub with a
// point put back where snapping leaves a gap over 1.5 steps (raster_points). A sample at exactly R
// from such a move lies within R + s^2 / (8 R) of its nearer end (the rim margin; 1 nm at least).
double rim_margin_mm(double pixel_mm, double output_step_mm, double radius_mm) {
  const double n_sub = std::max(1.0, std::ceil(pixel_mm / 0.01 - 1e-9));
  const double s =
      std::max(0.5 * pixel_mm + 2 * output_step_mm, 1.5 * std::max(output_step_mm, pixel_mm / n_sub));
  return std::min(DropCutter::kDefaultRimMarginMm + s * s / (8 * radius_mm), 0.5 * pixel_mm);
}

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

}  // namespace detail

using namespace detail;

Plan plan_toolpath(const HeightMap& design_in, const Machine& machine, const PlanOptions& opt) {
  design_in.validate();
  opt.validate();
  // Steps the machine can make: no two lines or layers closer than its coordinate step (and the
  // output's, when the file's language is coarser than the machine).
  const double resolution_mm = std::max(machine.coordinate_step_mm, opt.output_step_mm);
  const std::string step_name = machine.coordinate_step_mm >= opt.output_step_mm
                                    ? machine.name + "'s coordinate step"
                                    : "the output's coordinate step";
  require_machine_step(opt.stepover_mm, resolution_mm, "stepover_mm", step_name, "the finishing step-over");
  if (opt.rough) {
    const double rough_step =
        opt.rough_stepover_mm > 0 ? opt.rough_stepover_mm : 0.4 * opt.rough_tool.diameter_mm;
    require_machine_step(rough_step, resolution_mm, "rough_stepover_mm", step_name,
                         opt.rough_stepover_mm > 0
                             ? "the roughing step-over"
                             : "the roughing step-over (40 % of rough tool " + opt.rough_tool.spec() + ")");
    require_machine_step(opt.stepdown_mm, resolution_mm, "stepdown_mm", step_name, "the roughing step-down");
  }
  // Between samples a tool sinks below the sampled level by its profile at the nearest sample (up
  // to p / sqrt(2) away): a map too coarse for the tool is resampled (the triangulated surface
  // through its samples) until that is at most max_dip_mm.
  HeightMap design = design_in;
  {
    int n = 1;
    while (opt.tool.profile_mm(design_in.pixel_mm / n / std::sqrt(2.0)) > opt.max_dip_mm && n < 64) ++n;
    // The finishing raster's size before any of it is computed: lines across, toolpoints along
    // (every planning pixel / ceil(pixel / 0.01 mm)), in each raster direction.
    const double pp = design_in.pixel_mm / n;
    const double along_step = pp / std::max(1.0, std::ceil(pp / 0.01 - 1e-9));
    const double w = design_in.width_mm() + opt.tool.diameter_mm,
                 h = design_in.height_mm() + opt.tool.diameter_mm;
    double points = 0;
    if (opt.raster != Raster::kY) points += (h / opt.stepover_mm + 2) * (w / along_step + 1);
    if (opt.raster != Raster::kX) points += (w / opt.stepover_mm + 2) * (h / along_step + 1);
    require_toolpoints(points, "stepover_mm", opt.stepover_mm,
                       "the finishing raster over " + mm(w) + " x " + mm(h) + " mm at this step-over");
    if (n > 1 && design_in.nx >= 2 && design_in.ny >= 2) design = refine_triangulated(design_in, n);
  }
  const auto [zmin_f, zmax_f] = design.z_range();
  const double zmin = zmin_f, zmax = zmax_f;
  const Tool& tool = opt.tool;
  const double p = design.pixel_mm;
  require(tool.radius_mm() >= p, "tool radius (mm)", tool.radius_mm(),
          "must be at least the height map's pixel " + fmt(p) + " mm (use a finer map)");

  // Feeds and spindle within the machine's limits.
  auto check_tool = [&](const Tool& t, const std::string& role) {
    if (!machine.feed_xy_mm_per_s.contains(t.feed_mm_per_s))
      throw Error(ErrorCode::kInvalidArgument, role + " feed " + fmt(t.feed_mm_per_s) + " mm/s is outside " +
                                                   machine.name + "'s XY feed range [" +
                                                   fmt(machine.feed_xy_mm_per_s.min) + ", " +
                                                   fmt(machine.feed_xy_mm_per_s.max) + "] mm/s");
    if (!machine.feed_z_mm_per_s.contains(t.plunge_mm_per_s))
      throw Error(ErrorCode::kInvalidArgument, role + " plunge feed " + fmt(t.plunge_mm_per_s) +
                                                   " mm/s is outside " + machine.name + "'s Z feed range");
    if (!machine.spindle_rpm.contains(t.spindle_rpm))
      throw Error(ErrorCode::kInvalidArgument,
                  role + " spindle " + fmt(t.spindle_rpm) + " rpm is outside " + machine.name + "'s range [" +
                      fmt(machine.spindle_rpm.min) + ", " + fmt(machine.spindle_rpm.max) + "] rpm");
  };
  check_tool(tool, "finishing tool");
  if (opt.rough) check_tool(opt.rough_tool, "roughing tool");

  // Set-up: stock bottom at z = min(0, zmin), footprint centred on the design's.
  const double z_bottom = std::min(0.0, zmin);
  const double z_top = z_bottom + opt.stock.z_mm;
  const double design_h = zmax - z_bottom;
  if (design_h > machine.z_travel_mm)
    throw Error(ErrorCode::kInvalidArgument,
                "the surface is " + fmt(design_h) + " mm tall (z " + fmt(z_bottom) + " to " + fmt(zmax) +
                    " mm), more than " + machine.name + "'s Z travel of " + fmt(machine.z_travel_mm) + " mm");
  if (zmax > z_top + 1e-9)
    throw Error(ErrorCode::kInvalidArgument, "stock smaller than the lens: stock z = " + fmt(opt.stock.z_mm) +
                                                 " mm but the surface is " + fmt(design_h) + " mm tall");
  const double safe_z = z_top + opt.stock.safe_clearance_mm;
  if (safe_z - zmin > machine.z_travel_mm)
    throw Error(ErrorCode::kInvalidArgument,
                "the job needs " + fmt(safe_z - zmin) +
                    " mm of Z (stock top + safe clearance down to the floor), more than " + machine.name +
                    "'s Z travel of " + fmt(machine.z_travel_mm) + " mm");
  const double R_max = std::max(tool.radius_mm(), opt.rough ? opt.rough_tool.radius_mm() : 0.0);
  const double fx0 = design.origin_x_mm, fx1 = fx0 + design.width_mm();
  const double fy0 = design.origin_y_mm, fy1 = fy0 + design.height_mm();
  const double cx = 0.5 * (fx0 + fx1), cy = 0.5 * (fy0 + fy1);
  const double sx0 = cx - 0.5 * opt.stock.x_mm, sy0 = cy - 0.5 * opt.stock.y_mm;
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
    const double depth = opt.rough ? opt.stepdown_mm + opt.allowance_mm : z_top - zmin;
    if (depth > tool.cutting_length_mm())
      throw Error(ErrorCode::kInvalidArgument,
                  "the V-bit's cone is " + fmt(tool.cutting_length_mm()) + " mm long but must cut up to " +
                      fmt(depth) + " mm deep" +
                      (opt.rough ? " (step-down + allowance); use a smaller step-down"
                                 : "; rough first (--rough-tool flat:<mm>)"));
  }

  if (opt.rough) {
    // The roughing's size before any of it is computed: layers x rows x toolpoints per row (about
    // one per map pixel), over the region the roughing clears (as below, without the clamp band).
    const double Rr = opt.rough_tool.radius_mm();
    const double ext = std::max({Rr, 2 * tool.radius_mm() - Rr + p, Rr + opt.allowance_mm + p});
    const double rough_step =
        opt.rough_stepover_mm > 0 ? opt.rough_stepover_mm : 0.4 * opt.rough_tool.diameter_mm;
    const double layers = std::ceil(std::max(0.0, z_top - zmin - opt.allowance_mm) / opt.stepdown_mm);
    const double rows = std::min(opt.stock.y_mm, design.height_mm() + 2 * ext) / rough_step + 2;
    const double per_row =
        std::min(opt.stock.x_mm, design.width_mm() + 2 * ext) / std::max(p, opt.output_step_mm) + 1;
    require_toolpoints(layers * rows * per_row, "stepdown_mm", opt.stepdown_mm,
                       "the roughing (" + mm(layers) + " layers of " + mm(std::floor(rows)) +
                           " rows at this step-down and the rough tool's step-over)");
  }

  Plan plan;
  plan.job = opt.job;
  plan.machine = machine;
  Setup& su = plan.setup;
  su.origin = opt.origin;
  su.stock = opt.stock;
  su.stock_x0_mm = sx0;
  su.stock_y0_mm = sy0;
  su.safe_z_mm = safe_z;
  switch (opt.origin) {
    case Origin::kModel: break;
    case Origin::kStockCorner: su.offset_x_mm = sx0, su.offset_y_mm = sy0, su.offset_z_mm = z_top; break;
    case Origin::kStockCentre: su.offset_x_mm = cx, su.offset_y_mm = cy, su.offset_z_mm = z_top; break;
  }

  const Snap snap{opt.output_step_mm, su.offset_x_mm, su.offset_y_mm};

  // The finishing tool's reach: features it cannot get into (narrower than its tip). Its drop-cutter
  // takes samples up to the sagitta of the longest move between neighbouring finishing toolpoints
  // beyond its rim (dropcutter.h): a sample the rim grazes between two toolpoints holds the nearer
  // one up, and the cliff steps then carry the move across at that height.
  const DropCutter finish_dc(design, tool, zmin, rim_margin_mm(p, opt.output_step_mm, tool.radius_mm()));
  const ReachEnvelope reach_env = reach_envelope(finish_dc);
  const Residual reach = reach_residual(finish_dc, reach_env);
  if (reach.max_mm > opt.reach_tol_mm)
    throw Error(ErrorCode::kInvalidArgument,
                "tool " + tool.spec() + " cannot reach a feature narrower than its tip at x = " +
                    fmt(reach.x_mm) + " mm, y = " + fmt(reach.y_mm) + " mm (it leaves " + fmt(reach.max_mm) +
                    " mm of material, more than reach_tol_mm = " + fmt(opt.reach_tol_mm) +
                    " mm; accept it with a larger --reach-tol-mm, or choose a tool with a finer tip)");
  plan.summary.unreached_mm = reach.max_mm;
  plan.summary.planning_pixel_mm = design.pixel_mm;
  plan.summary.scallop_mm = tool.scallop_height_mm(opt.stepover_mm);

  // Roughing.
  ShankGuard guard;  // filled by the roughing for a V-bit (roughing.cpp)
  if (opt.rough) {
    const double Rr = opt.rough_tool.radius_mm();
    // Clear everything the finishing tool reaches (its centres go R beyond the map, its radius R
    // further, and a sample more), within the stock less the clamping band: a V-bit meeting uncut
    // stock there would bury its shank. The outermost rows stand off the map by more than the
    // allowance-offset tool's radius, so that they go down to the floor.
    const double ext = std::max({Rr, 2 * tool.radius_mm() - Rr + p, Rr + opt.allowance_mm + p});
    const double mx = sx0 + opt.stock.clamp_margin_mm + Rr, my = sy0 + opt.stock.clamp_margin_mm + Rr;
    const double Mx = sx0 + opt.stock.x_mm - opt.stock.clamp_margin_mm - Rr;
    const double My = sy0 + opt.stock.y_mm - opt.stock.clamp_margin_mm - Rr;
    const Region reg{std::max(mx, fx0 - ext), std::min(Mx, fx1 + ext), std::max(my, fy0 - ext),
                     std::min(My, fy1 + ext)};
    plan.operations.push_back(
        plan_roughing(design, opt, snap, reg, z_top, zmin, safe_z, plan.summary, &guard));
  }

  // Finishing raster.
  {
    Operation op{"finish", tool, {}};
    const double R = tool.radius_mm();
    const Region reg{fx0 - R, fx1 + R, fy0 - R, fy1 + R};
    Builder b(op.moves, safe_z);
    CuspEstimate cusps(finish_dc, reach_env);
    std::vector<bool> dirs;
    if (opt.raster != Raster::kY) dirs.push_back(true);
    if (opt.raster != Raster::kX) dirs.push_back(false);
    double gouge = 0;
    for (bool along_x : dirs) {
      const auto across = along_x ? line_positions(reg.y0, reg.y1, opt.stepover_mm)
                                  : line_positions(reg.x0, reg.x1, opt.stepover_mm);
      const auto [k0, k1] = along_x ? sample_span(reg.x0, reg.x1, design.origin_x_mm, p)
                                    : sample_span(reg.y0, reg.y1, design.origin_y_mm, p);
      Progress prog(along_x ? "cam: finishing X" : "cam: finishing Y", across.size());
      bool first = true;
      for (std::size_t l = 0; l < across.size(); ++l) {
        const double c = along_x ? snap.y(across[l]) : snap.x(across[l]);
        LinePoints lp =
            raster_points(finish_dc, snap, along_x, c, k0, k1, along_x ? reg.x1 : reg.y1, opt.output_step_mm);
        guard_line(guard, design, along_x, lp);  // no stock above the V-bit's cone
        if (opt.cusp_fill) cusps.add(along_x, lp.est);
        std::vector<Move>& pts = lp.pts;
        if (l % 2 == 1) std::reverse(pts.begin(), pts.end());
        lift_chords(finish_dc, pts, 0.5 * opt.chord_tol_mm);
        pts = step_cliffs(finish_dc, pts, 0.5 * opt.chord_tol_mm);
        if (!first) {
          // Zig-zag link: a drop-cutter path across from the previous line's end, at the boundary.
          gouge = std::max(gouge, cut_link(finish_dc, snap, op.moves.back(), pts.front(), opt.chord_tol_mm, b,
                                           plan.summary, guard));
        }
        plan.summary.points_before_simplify += static_cast<long>(pts.size());
        const auto kept = simplify(pts, opt.chord_tol_mm);
        gouge = std::max(gouge, chord_gouge(pts, kept));
        b.pass(first ? kept : std::vector<Move>(kept.begin() + 1, kept.end()), tool, !first);
        first = false;
        prog.advance();
      }
      prog.finish();
      b.retract();
    }
    if (opt.cusp_fill)
      gouge = std::max(gouge,
                       cut_cusp_fills(cusps, finish_dc, snap, dirs.back(), reg, opt, b, plan.summary, guard));
    plan.summary.max_gouge_mm = gouge;
    plan.operations.push_back(std::move(op));
  }

  // Summary: toolpoints, time, bounds in the output frame.
  PlanSummary& sm = plan.summary;
  Move cur{MoveType::kRapid, sx0, sy0, safe_z, 0};
  bool have = false;
  for (const auto& op : plan.operations) {
    sm.estimated_minutes += estimate_seconds(op.moves, machine, cur) / 60.0;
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
  return plan;
}

}  // namespace appfab::cam
