// Finishing (contract in appfab/cam/toolpath.h): the finishing tool's reach, the raster lines at the
// step-over with their links, and the cusp fill. The planner's phases are in toolpath.cpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "appfab/cam/cusp_fill.h"
#include "appfab/cam/dropcutter.h"
#include "appfab/core/error.h"
#include "appfab/core/progress.h"
#include "toolpath_internal.h"

namespace appfab::cam::detail {
namespace {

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

// Where the straight move a -> b passes more than tol_mm below the exact tip height between them,
// or may fall off a cliff (is_cliff), appends a step (step_corner).
void step_if_below(const DropCutter& dc, const Move& a, const Move& b, double tol_mm,
                   std::vector<Move>& out) {
  if (!is_cliff(dc.tool(), a, b, tol_mm)) {
    double err = 0;
    for (double t : {0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875})
      err = std::max(err, dc.tip_at(a.x_mm + t * (b.x_mm - a.x_mm), a.y_mm + t * (b.y_mm - a.y_mm)) -
                              (a.z_mm + t * (b.z_mm - a.z_mm)));
    if (err <= tol_mm) return;
  }
  out.push_back(step_corner(a, b));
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
    if (is_cliff(dc.tool(), a, b, tol_mm)) out.push_back(step_corner(a, b));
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

}  // namespace

// The finishing tool's reach: features it cannot get into (narrower than its tip). Its drop-cutter
// takes samples up to the sagitta of the longest move between neighbouring finishing toolpoints
// beyond its rim (dropcutter.h): a sample the rim grazes between two toolpoints holds the nearer
// one up, and the cliff steps then carry the move across at that height.
FinishingReach::FinishingReach(const Job& job, const PlanOptions& opt)
    : dc(job.design, opt.tool, job.zmin_mm,
         rim_margin_mm(job.design.pixel_mm, opt.output_step_mm, opt.tool.radius_mm())),
      env(reach_envelope(dc)),
      unreached(reach_residual(dc, env)) {
  if (unreached.max_mm > opt.reach_tol_mm)
    throw Error(ErrorCode::kInvalidArgument,
                "tool " + opt.tool.spec() +
                    " cannot reach a feature narrower than its tip at x = " + fmt(unreached.x_mm) +
                    " mm, y = " + fmt(unreached.y_mm) + " mm (it leaves " + fmt(unreached.max_mm) +
                    " mm of material, more than reach_tol_mm = " + fmt(opt.reach_tol_mm) +
                    " mm; accept it with a larger --reach-tol-mm, or choose a tool with a finer tip)");
}

// Finishing: the raster (zig-zag lines in each direction, linked along the boundary, each line
// lifted to the shank guard, its chords lifted to the exact tip, its cliffs stepped, simplified),
// then the cusp fill; summary.max_gouge_mm is the largest chord gouge of the simplification.
Operation plan_finishing(const Job& job, const FinishingReach& reach, const PlanOptions& opt,
                         const Snap& snap, const ShankGuard& guard, PlanSummary& summary) {
  const Tool& tool = opt.tool;
  const DropCutter& finish_dc = reach.dc;
  const HeightMap& design = job.design;
  const double p = design.pixel_mm;
  Operation op{"finish", tool, {}};
  const double R = tool.radius_mm();
  const Region& f = job.footprint;
  const Region reg{f.x0 - R, f.x1 + R, f.y0 - R, f.y1 + R};
  Builder b(op.moves, job.safe_z_mm);
  CuspEstimate cusps(finish_dc, reach.env);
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
                                         summary, guard));
      }
      summary.points_before_simplify += static_cast<long>(pts.size());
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
    gouge = std::max(gouge, cut_cusp_fills(cusps, finish_dc, snap, dirs.back(), reg, opt, b, summary, guard));
  summary.max_gouge_mm = gouge;
  return op;
}

}  // namespace appfab::cam::detail
