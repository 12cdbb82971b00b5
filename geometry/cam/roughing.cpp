// Roughing with a flat end mill (spec §4.5; contract in appfab/cam/toolpath.h).
//
// The finishing V-bit cuts only up to its cone's length above its tip; past a wall taller than that
// its tip drops to the floor while its shank still stands beside the wall, so every bit of stock
// the roughing leaves there, above tip + cone within the V-bit's radius, is a shank rub. The
// roughing therefore takes the wall-adjacent material itself:
//  - Lateral allowance below one map pixel (lat = pixel / 2; the vertical allowance is kept): the
//    flat end's centre comes within R + lat of a wall sample, so it reaches the first floor sample
//    beside the wall (p from the wall sample; R + lat - p < R).
//  - Toolpoints on the output's coordinate grid, their heights computed there (nothing moves them
//    after the drop-cutter), at most 2 lat apart along a pass, with steps where neighbours differ
//    (step_cliffs; a flat end has no profile slope): across at the higher height, then straight down.
//    A sample within R of such a move is within R + lat of one of its ends, so no move cuts it.
//  - A contour pass per layer along the boundary of the region where the flat end's centre can go
//    down to the layer (marching squares on the map's grid; each boundary point placed where the
//    first sample above the layer enters the R + lat disk along the grid edge, then on the output
//    grid inside the region), which removes the ledges the rows leave along walls in any direction.
//  - No vertical allowance where the V-bit could meet it above its cone: a cell's stock must stay
//    below every V-bit tip within R of it plus the cone; the tip is at least the design at its
//    nearest sample (less the profile at p / sqrt(2)), so a toolpoint whose flat end would leave
//    allowance above min(design within R_rough + lat + R_vbit + 2 p) + cone cuts to the design's
//    drop-cutter height instead (the allowance on a tall wall's rim).
#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "appfab/core/progress.h"
#include "toolpath_internal.h"

namespace appfab::cam::detail {
namespace {

// The design with its floor outside the map.
struct Padded {
  const HeightMap& m;
  float floor;
  float at(int i, int j) const { return i >= 0 && j >= 0 && i < m.nx && j < m.ny ? m.at(i, j) : floor; }
};

// out[k] = op over src[k .. k + 2w] for k < n (src holds n + 2w values); van Herk / Gil-Werman.
template <class Op>
void sliding(const float* src, int n, int w, float* out, Op op, std::vector<float>& g,
             std::vector<float>& h) {
  const int len = n + 2 * w, B = 2 * w + 1;
  g.resize(static_cast<std::size_t>(len)), h.resize(static_cast<std::size_t>(len));
  for (int k = 0; k < len; ++k) g[k] = k % B == 0 ? src[k] : op(g[k - 1], src[k]);
  for (int k = len - 1; k >= 0; --k) h[k] = (k % B == B - 1 || k == len - 1) ? src[k] : op(h[k + 1], src[k]);
  for (int k = 0; k < n; ++k) out[k] = op(h[k], g[k + 2 * w]);
}

// Values on the map's sample nodes i in [i0, i1], j in [j0, j1] (indices may lie outside the map).
struct NodeGrid {
  int i0 = 0, j0 = 0, w = 0, h = 0;
  std::vector<float> v;
  float at(int i, int j) const { return v[static_cast<std::size_t>(j - j0) * w + (i - i0)]; }
  float nearest(const HeightMap& m, double x, double y) const {
    const int i =
        std::clamp(static_cast<int>(std::lround((x - m.origin_x_mm) / m.pixel_mm - 0.5)), i0, i0 + w - 1);
    const int j =
        std::clamp(static_cast<int>(std::lround((y - m.origin_y_mm) / m.pixel_mm - 0.5)), j0, j0 + h - 1);
    return at(i, j);
  }
};

// The flat end's tip height (the highest sample within rho) at every node; exact on the samples.
NodeGrid flat_tip_grid(const Padded& d, double rho, int i0, int i1, int j0, int j1) {
  const double p = d.m.pixel_mm;
  NodeGrid g{i0, j0, i1 - i0 + 1, j1 - j0 + 1, {}};
  g.v.assign(static_cast<std::size_t>(g.w) * g.h, -std::numeric_limits<float>::infinity());
  const int K = static_cast<int>(std::floor(rho / p + 1e-9));
  std::vector<float> src, tmp(static_cast<std::size_t>(g.w)), ga, ha;
  auto mx = [](float a, float b) { return std::max(a, b); };
  for (int j = j0; j <= j1; ++j) {
    float* out = g.v.data() + static_cast<std::size_t>(j - j0) * g.w;
    for (int dv = -K; dv <= K; ++dv) {
      const double dy = dv * p;
      const int w = static_cast<int>(std::floor(std::sqrt(std::max(0.0, rho * rho - dy * dy)) / p + 1e-9));
      src.resize(static_cast<std::size_t>(g.w + 2 * w));
      for (int t = 0; t < g.w + 2 * w; ++t) src[static_cast<std::size_t>(t)] = d.at(i0 - w + t, j + dv);
      sliding(src.data(), g.w, w, tmp.data(), mx, ga, ha);
      for (int t = 0; t < g.w; ++t) out[t] = std::max(out[t], tmp[static_cast<std::size_t>(t)]);
    }
  }
  return g;
}

// min over the square |di|, |dj| <= r of the padded design, plus add_mm, at every node.
NodeGrid square_min_grid(const Padded& d, int r, float add_mm, int i0, int i1, int j0, int j1) {
  NodeGrid g{i0, j0, i1 - i0 + 1, j1 - j0 + 1, {}};
  const int H = g.h + 2 * r;
  std::vector<float> rows(static_cast<std::size_t>(H) * g.w), src, col(static_cast<std::size_t>(H)), out, ga,
      ha;
  auto mn = [](float a, float b) { return std::min(a, b); };
  src.resize(static_cast<std::size_t>(g.w + 2 * r));
  for (int t = 0; t < H; ++t) {
    for (int k = 0; k < g.w + 2 * r; ++k) src[static_cast<std::size_t>(k)] = d.at(i0 - r + k, j0 - r + t);
    sliding(src.data(), g.w, r, rows.data() + static_cast<std::size_t>(t) * g.w, mn, ga, ha);
  }
  g.v.resize(static_cast<std::size_t>(g.w) * g.h);
  out.resize(static_cast<std::size_t>(g.h));
  for (int i = 0; i < g.w; ++i) {
    for (int t = 0; t < H; ++t)
      col[static_cast<std::size_t>(t)] = rows[static_cast<std::size_t>(t) * g.w + i];
    sliding(col.data(), g.h, r, out.data(), mn, ga, ha);
    for (int j = 0; j < g.h; ++j)
      g.v[static_cast<std::size_t>(j) * g.w + i] = out[static_cast<std::size_t>(j)] + add_mm;
  }
  return g;
}

class Rougher {
 public:
  Rougher(const HeightMap& design, const PlanOptions& opt, const Snap& snap, const Region& reg, double zmin)
      : m_(design),
        opt_(opt),
        snap_(snap),
        reg_(reg),
        pad_{design, static_cast<float>(zmin)},
        p_(design.pixel_mm),
        lat_(0.5 * design.pixel_mm),
        rho_(opt.rough_tool.radius_mm() + lat_),
        dc_(design, offset_tool(opt.rough_tool, lat_), zmin) {
    std::tie(ni0_, ni1_) = sample_span(reg.x0, reg.x1, m_.origin_x_mm, p_);
    std::tie(nj0_, nj1_) = sample_span(reg.y0, reg.y1, m_.origin_y_mm, p_);
    tip_ = flat_tip_grid(pad_, rho_, ni0_, ni1_, nj0_, nj1_);
    if (opt.tool.kind == ToolKind::kVBit) {
      const int r = static_cast<int>(std::ceil((rho_ + opt.tool.radius_mm()) / p_)) + 2;
      const double add = opt.tool.cutting_length_mm() - opt.tool.profile_mm(p_ / std::sqrt(2.0));
      cap_ = square_min_grid(pad_, r, static_cast<float>(add), ni0_, ni1_, nj0_, nj1_);
    }
    // Along a pass, toolpoints at most 2 lat apart once on the output grid.
    const double s = opt.output_step_mm;
    row_stride_ = std::max(1, static_cast<int>(std::floor(2 * lat_ / s + 1e-9)));
    seg_max_mm_ = std::max(s, 2 * lat_ - 1.5 * s);
  }

  // The flat end's height at (x, y): its tip (highest sample within R + lat) plus the allowance,
  // capped where the V-bit would meet the allowance above its cone, never below the tip.
  double z_at(double x, double y) const {
    const double t = tip_at(x, y);
    const double cap = cap_.v.empty() ? std::numeric_limits<double>::infinity() : cap_.nearest(m_, x, y);
    return std::max(t, std::min(t + opt_.allowance_mm, cap));
  }
  double node_z(int i, int j) const {
    const double t = tip_.at(i, j);
    const double cap = cap_.v.empty() ? std::numeric_limits<double>::infinity() : cap_.at(i, j);
    return std::max(t, std::min(t + opt_.allowance_mm, cap));
  }

  // The guard from the roughing's moves (toolpath_internal.h): S from each feed move; the exact
  // radius is R_vbit + the finishing moves' length (toolpoints 0.01 mm apart, links half a pixel),
  // the coarse one a pixel more (the nearest node is within p / sqrt 2); the lowest tip allowed
  // keeps chord_tol_mm in hand for the simplified moves, which pass up to that below a toolpoint.
  ShankGuard guard(const std::vector<Move>& moves, double z_top) const {
    const double Rv = opt_.tool.radius_mm(), Rr = opt_.rough_tool.radius_mm();
    const double exact = Rv + std::max(0.01, 0.5 * p_) + 1e-3, wide = exact + p_;
    const auto [gi0, gi1] =
        sample_span(m_.origin_x_mm - Rv, m_.origin_x_mm + m_.width_mm() + Rv, m_.origin_x_mm, p_);
    const auto [gj0, gj1] =
        sample_span(m_.origin_y_mm - Rv, m_.origin_y_mm + m_.height_mm() + Rv, m_.origin_y_mm, p_);
    const int K = static_cast<int>(std::ceil(wide / p_)) + 1;
    const int si0 = gi0 - K, sj0 = gj0 - K;
    HeightMap S(gi1 - gi0 + 1 + 2 * K, gj1 - gj0 + 1 + 2 * K, p_, m_.origin_x_mm + si0 * p_,
                m_.origin_y_mm + sj0 * p_, static_cast<float>(z_top));
    const double r2 = (Rr - 1e-6) * (Rr - 1e-6);
    for (std::size_t k = 1; k < moves.size(); ++k) {
      const Move &a = moves[k - 1], &b = moves[k];
      // The writer rounds Z up to the output step.
      const float z = static_cast<float>(std::max(a.z_mm, b.z_mm) + opt_.output_step_mm);
      if (b.type != MoveType::kFeed || z >= z_top) continue;
      const int i0 = std::max(
          0, static_cast<int>(std::floor((std::min(a.x_mm, b.x_mm) - Rr - S.origin_x_mm) / p_ - 0.5)));
      const int i1 = std::min(
          S.nx - 1, static_cast<int>(std::ceil((std::max(a.x_mm, b.x_mm) + Rr - S.origin_x_mm) / p_ - 0.5)));
      const int j0 = std::max(
          0, static_cast<int>(std::floor((std::min(a.y_mm, b.y_mm) - Rr - S.origin_y_mm) / p_ - 0.5)));
      const int j1 = std::min(
          S.ny - 1, static_cast<int>(std::ceil((std::max(a.y_mm, b.y_mm) + Rr - S.origin_y_mm) / p_ - 0.5)));
      const double dx = b.x_mm - a.x_mm, dy = b.y_mm - a.y_mm, L2 = dx * dx + dy * dy;
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          const double qx = S.x_mm(i) - a.x_mm, qy = S.y_mm(j) - a.y_mm;
          const double t = L2 > 0 ? std::clamp((qx * dx + qy * dy) / L2, 0.0, 1.0) : 0.0;
          const double ex = qx - t * dx, ey = qy - t * dy;
          if (ex * ex + ey * ey <= r2) S.at(i, j) = std::min(S.at(i, j), z);
        }
    }
    const NodeGrid top =
        flat_tip_grid(Padded{S, static_cast<float>(z_top)}, wide, gi0 - si0, gi1 - si0, gj0 - sj0, gj1 - sj0);
    ShankGuard g;
    g.z_top_mm = z_top, g.radius_mm = exact;
    g.cone_mm = opt_.tool.cutting_length_mm() - opt_.chord_tol_mm;
    g.coarse = HeightMap(top.w, top.h, p_, m_.origin_x_mm + gi0 * p_, m_.origin_y_mm + gj0 * p_);
    for (std::size_t k = 0; k < top.v.size(); ++k)
      g.coarse.z_mm[k] = top.v[k] - static_cast<float>(g.cone_mm);
    g.S = std::move(S);
    return g;
  }

  Operation run(double z_top, double zmin, double safe_z, PlanSummary& sm) {
    Operation op{"rough", opt_.rough_tool, {}};
    Builder b(op.moves, safe_z);
    const double step =
        opt_.rough_stepover_mm > 0 ? opt_.rough_stepover_mm : 0.4 * opt_.rough_tool.diameter_mm;
    std::vector<double> ys;
    for (double y : line_positions(reg_.y0, reg_.y1, step))
      ys.push_back(inside(y, reg_.y0, reg_.y1, snap_.off_y));
    const std::vector<double> xs = grid_positions(reg_.x0, reg_.x1, snap_.off_x);
    std::vector<std::vector<double>> zr(ys.size());
    for (std::size_t l = 0; l < ys.size(); ++l)
      for (double x : xs) zr[l].push_back(z_at(x, ys[l]));
    const double z_last = zmin + opt_.allowance_mm;
    Progress prog("cam: roughing", 0);
    for (double z_prev = z_top; z_prev > z_last + 1e-9;) {
      const double z_layer = std::max(z_last, z_prev - opt_.stepdown_mm);
      for (std::size_t l = 0; l < ys.size(); ++l) {
        std::vector<Move> pass;
        for (std::size_t k = 0; k < xs.size(); ++k) {
          const double zc = zr[l][k];
          if (zc < z_prev - 1e-9)
            pass.push_back(
                {MoveType::kFeed, xs[k], ys[l], std::max(z_layer, zc), opt_.rough_tool.feed_mm_per_s});
          else
            emit(pass, b, sm);
        }
        emit(pass, b, sm);
      }
      for (auto& loop : contours(z_layer)) emit(loop, b, sm);
      z_prev = z_layer;
      prog.advance();
    }
    b.retract();
    prog.finish();
    return op;
  }

 private:
  static Tool offset_tool(const Tool& t, double lat) {
    Tool o = t;
    o.diameter_mm = t.diameter_mm + 2 * lat;
    return o;
  }

  double tip_at(double x, double y) const {  // highest sample within rho (the floor outside the map)
    const double r2 = rho_ * rho_;
    const int j_lo = static_cast<int>(std::ceil((y - rho_ - m_.origin_y_mm) / p_ - 0.5)) - 1;
    const int j_hi = static_cast<int>(std::floor((y + rho_ - m_.origin_y_mm) / p_ - 0.5)) + 1;
    float best = -std::numeric_limits<float>::infinity();
    for (int j = j_lo; j <= j_hi; ++j) {
      const double dy = m_.y_mm(j) - y;
      if (dy * dy > r2) continue;
      const double hw = std::sqrt(r2 - dy * dy);
      int i_lo = static_cast<int>(std::ceil((x - hw - m_.origin_x_mm) / p_ - 0.5)) - 1;
      int i_hi = static_cast<int>(std::floor((x + hw - m_.origin_x_mm) / p_ - 0.5)) + 1;
      auto in = [&](int i) {
        const double dx = m_.x_mm(i) - x;
        return dx * dx + dy * dy <= r2;
      };
      while (i_lo <= i_hi && !in(i_lo)) ++i_lo;
      while (i_hi >= i_lo && !in(i_hi)) --i_hi;
      if (i_lo > i_hi) continue;
      if (j < 0 || j >= m_.ny || i_lo < 0 || i_hi >= m_.nx) best = std::max(best, pad_.floor);
      const int a = std::max(i_lo, 0), c = std::min(i_hi, m_.nx - 1);
      if (j >= 0 && j < m_.ny && a <= c) {
        const float* row = m_.z_mm.data() + static_cast<std::size_t>(j) * m_.nx;
        best = std::max(best, *std::max_element(row + a, row + c + 1));
      }
    }
    return std::isfinite(best) ? best : pad_.floor;
  }

  // v on the output grid, inside [lo, hi].
  double inside(double v, double lo, double hi, double off) const {
    const double s = opt_.output_step_mm;
    double g = std::round((v - off) / s) * s + off;
    if (g < lo - 1e-9) g += s;
    if (g > hi + 1e-9) g -= s;
    return g;
  }
  // Output-grid positions in [lo, hi] every row_stride_ steps, both ends included.
  std::vector<double> grid_positions(double lo, double hi, double off) const {
    const double s = opt_.output_step_mm;
    const long k0 = static_cast<long>(std::ceil((lo - off) / s - 1e-9)),
               k1 = static_cast<long>(std::floor((hi - off) / s + 1e-9));
    std::vector<double> v;
    for (long k = k0; k <= k1; k += row_stride_) v.push_back(off + k * s);
    if (!v.empty() && v.back() < off + k1 * s - 1e-9) v.push_back(off + k1 * s);
    return v;
  }

  void emit(std::vector<Move>& pts, Builder& b, PlanSummary& sm) const {
    if (pts.empty()) return;
    const auto stepped = step_cliffs(dc_, pts, 0.5 * opt_.chord_tol_mm);
    sm.points_before_simplify += static_cast<long>(stepped.size());
    b.pass(simplify(stepped, opt_.chord_tol_mm), opt_.rough_tool, false);
    pts.clear();
  }

  Move point(double x, double y, double z_layer) const {
    return {MoveType::kFeed, x, y, std::max(z_layer, z_at(x, y)), opt_.rough_tool.feed_mm_per_s};
  }

  // The boundary point on the grid edge from node u (inside: node_z <= z) to w (outside): where
  // the first sample that lifts the flat end above z enters its rho disk, then the output-grid
  // point nearest it that is inside (or u's, when none is).
  Move crossing(int ui, int uj, int wi, int wj, double z) const {
    const double ux = m_.x_mm(ui), uy = m_.y_mm(uj), wx = m_.x_mm(wi), wy = m_.y_mm(wj);
    double t = 0;
    if (wi >= ni0_ && wi <= ni1_ && wj >= nj0_ && wj <= nj1_) {
      const bool capped = !cap_.v.empty() && cap_.at(ui, uj) <= z;
      const double theta = capped ? z : z - opt_.allowance_mm;
      const double r2 = rho_ * rho_, dx = wx - ux, dy = wy - uy, A = dx * dx + dy * dy;
      t = 1;
      const int K = static_cast<int>(std::ceil(rho_ / p_)) + 1;
      for (int j = wj - K; j <= wj + K; ++j)
        for (int i = wi - K; i <= wi + K; ++i) {
          const double sx = m_.x_mm(i), sy = m_.y_mm(j);
          const double ex = ux - sx, ey = uy - sy, C = ex * ex + ey * ey - r2;
          if (C <= 0 || (sx - wx) * (sx - wx) + (sy - wy) * (sy - wy) > r2 || pad_.at(i, j) <= theta)
            continue;
          const double B = 2 * (ex * dx + ey * dy);
          t = std::min(t, (-B - std::sqrt(std::max(0.0, B * B - 4 * A * C))) / (2 * A));
        }
    }
    const double px = ux + t * (wx - ux), py = uy + t * (wy - uy), s = opt_.output_step_mm;
    const double fx = std::floor((px - snap_.off_x) / s) * s + snap_.off_x;
    const double fy = std::floor((py - snap_.off_y) / s) * s + snap_.off_y;
    std::vector<std::pair<double, Move>> cands;
    for (double cx : {fx, fx + s})
      for (double cy : {fy, fy + s})
        if (cx >= reg_.x0 - 1e-9 && cx <= reg_.x1 + 1e-9 && cy >= reg_.y0 - 1e-9 && cy <= reg_.y1 + 1e-9)
          cands.push_back(
              {(cx - ux) * (wx - ux) + (cy - uy) * (wy - uy), Move{MoveType::kFeed, cx, cy, 0, 0}});
    std::sort(cands.begin(), cands.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& c : cands) {
      const Move mv = point(c.second.x_mm, c.second.y_mm, z);
      if (mv.z_mm <= z + 1e-9) return mv;
    }
    return point(inside(ux, reg_.x0, reg_.x1, snap_.off_x), inside(uy, reg_.y0, reg_.y1, snap_.off_y), z);
  }

  // Closed contours of the region {node_z <= z} (marching squares; nodes outside the region are
  // outside), each as a dense line of toolpoints at the layer's height (higher where the flat
  // end's height is).
  std::vector<std::vector<Move>> contours(double z) const {
    const int W = ni1_ - ni0_ + 3, H = nj1_ - nj0_ + 3;  // with a ring of outside nodes
    std::vector<char> in(static_cast<std::size_t>(W) * H, 0);
    for (int j = nj0_; j <= nj1_; ++j)
      for (int i = ni0_; i <= ni1_; ++i)
        in[static_cast<std::size_t>(j - nj0_ + 1) * W + (i - ni0_ + 1)] = node_z(i, j) <= z + 1e-9;
    auto I = [&](int a, int c) { return in[static_cast<std::size_t>(c) * W + a] != 0; };
    // Edge ids: 2 (c W + a) for (a, c)-(a + 1, c), + 1 for (a, c)-(a, c + 1).
    auto hid = [&](int a, int c) { return 2L * (static_cast<long>(c) * W + a); };
    auto vid = [&](int a, int c) { return 2L * (static_cast<long>(c) * W + a) + 1; };
    std::unordered_map<long, std::pair<long, long>> nb;
    std::vector<long> order;
    auto link = [&](long e, long f) {
      for (auto [x, y] : {std::pair{e, f}, std::pair{f, e}}) {
        auto it = nb.find(x);
        if (it == nb.end()) {
          nb.emplace(x, std::pair{y, -1L});
          order.push_back(x);
        } else {
          it->second.second = y;
        }
      }
    };
    for (int c = 0; c + 1 < H; ++c)
      for (int a = 0; a + 1 < W; ++a) {
        const bool n0 = I(a, c), n1 = I(a + 1, c), n2 = I(a + 1, c + 1), n3 = I(a, c + 1);
        const int code = n0 | n1 << 1 | n2 << 2 | n3 << 3;
        if (code == 0 || code == 15) continue;
        const long e0 = hid(a, c), e1 = vid(a + 1, c), e2 = hid(a, c + 1), e3 = vid(a, c);
        if (code == 5) {  // saddles: the inside corners stay apart
          link(e0, e3), link(e1, e2);
        } else if (code == 10) {
          link(e0, e1), link(e2, e3);
        } else {
          std::vector<long> es;
          if (n0 != n1) es.push_back(e0);
          if (n1 != n2) es.push_back(e1);
          if (n3 != n2) es.push_back(e2);
          if (n0 != n3) es.push_back(e3);
          link(es[0], es[1]);
        }
      }
    auto edge_point = [&](long e) {
      const long cell = e / 2;
      const int a = static_cast<int>(cell % W), c = static_cast<int>(cell / W);
      const int a2 = e % 2 ? a : a + 1, c2 = e % 2 ? c + 1 : c;
      const bool first_in = I(a, c);
      const int ui = (first_in ? a : a2) + ni0_ - 1, uj = (first_in ? c : c2) + nj0_ - 1;
      const int wi = (first_in ? a2 : a) + ni0_ - 1, wj = (first_in ? c2 : c) + nj0_ - 1;
      return crossing(ui, uj, wi, wj, z);
    };
    std::vector<std::vector<Move>> loops;
    std::unordered_map<long, char> done;
    for (long start : order) {
      if (done.count(start)) continue;
      std::vector<Move> pts;
      long prev = -1, cur = start;
      while (true) {
        done[cur] = 1;
        const Move mv = edge_point(cur);
        if (pts.empty() || pts.back().x_mm != mv.x_mm || pts.back().y_mm != mv.y_mm) pts.push_back(mv);
        const auto& n = nb.at(cur);
        const long next = n.first != prev ? n.first : n.second;
        prev = cur, cur = next;
        if (cur == start || cur < 0 || done.count(cur)) break;
      }
      if (pts.size() > 1) pts.push_back(pts.front());
      loops.push_back(densify(pts, z));
    }
    return loops;
  }

  // Points between neighbours farther apart than seg_max_mm_ (on the output grid), so that the
  // steps of step_cliffs keep every move within R + lat of its ends' samples.
  std::vector<Move> densify(const std::vector<Move>& pts, double z) const {
    std::vector<Move> out;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      if (k > 0) {
        const Move &a = pts[k - 1], &b = pts[k];
        const int n =
            static_cast<int>(std::ceil(std::hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm) / seg_max_mm_ - 1e-9));
        for (int q = 1; q < n; ++q) {
          const Move mv = point(snap_.x(a.x_mm + (b.x_mm - a.x_mm) * q / n),
                                snap_.y(a.y_mm + (b.y_mm - a.y_mm) * q / n), z);
          if (out.back().x_mm != mv.x_mm || out.back().y_mm != mv.y_mm) out.push_back(mv);
        }
      }
      if (out.empty() || out.back().x_mm != pts[k].x_mm || out.back().y_mm != pts[k].y_mm)
        out.push_back(pts[k]);
    }
    return out;
  }

  const HeightMap& m_;
  const PlanOptions& opt_;
  const Snap& snap_;
  Region reg_;
  Padded pad_;
  double p_, lat_, rho_;
  DropCutter dc_;  // the lateral-allowance-offset flat end (step_cliffs reads its profile)
  int ni0_ = 0, ni1_ = 0, nj0_ = 0, nj1_ = 0;
  NodeGrid tip_, cap_;
  int row_stride_ = 1;
  double seg_max_mm_ = 0;
};

}  // namespace

Operation plan_roughing(const HeightMap& design, const PlanOptions& opt, const Snap& snap, const Region& reg,
                        double z_top, double zmin, double safe_z, PlanSummary& summary, ShankGuard* guard) {
  Rougher r(design, opt, snap, reg, zmin);
  Operation op = r.run(z_top, zmin, safe_z, summary);
  if (guard && opt.tool.kind == ToolKind::kVBit) *guard = r.guard(op.moves, z_top);
  return op;
}

double ShankGuard::at(double x_mm, double y_mm, double z_mm) const {
  const HeightMap& c = coarse;
  const int i =
      std::clamp(static_cast<int>(std::lround((x_mm - c.origin_x_mm) / c.pixel_mm - 0.5)), 0, c.nx - 1);
  const int j =
      std::clamp(static_cast<int>(std::lround((y_mm - c.origin_y_mm) / c.pixel_mm - 0.5)), 0, c.ny - 1);
  if (c.at(i, j) <= z_mm) return z_mm;
  // The exact disk: S's nodes within radius_mm (outside S: the uncut stock top).
  const double p = S.pixel_mm, r2 = radius_mm * radius_mm;
  const int a0 = static_cast<int>(std::floor((x_mm - radius_mm - S.origin_x_mm) / p - 0.5));
  const int a1 = static_cast<int>(std::ceil((x_mm + radius_mm - S.origin_x_mm) / p - 0.5));
  const int b0 = static_cast<int>(std::floor((y_mm - radius_mm - S.origin_y_mm) / p - 0.5));
  const int b1 = static_cast<int>(std::ceil((y_mm + radius_mm - S.origin_y_mm) / p - 0.5));
  double top = -std::numeric_limits<double>::infinity();
  for (int b = b0; b <= b1; ++b)
    for (int a = a0; a <= a1; ++a) {
      const double dx = S.x_mm(a) - x_mm, dy = S.y_mm(b) - y_mm;
      if (dx * dx + dy * dy > r2) continue;
      top = std::max(top,
                     a >= 0 && b >= 0 && a < S.nx && b < S.ny ? static_cast<double>(S.at(a, b)) : z_top_mm);
    }
  return std::max(z_mm, top - cone_mm);
}

}  // namespace appfab::cam::detail
