// Universal steganographic lenses, spec §4.4: dart throwing (§4.4.1), in-painting and camouflage
// (§4.4.2), orientation ⇄ heights to convergence (§4.4.3).
#include "appfab/lens/universal.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include <Eigen/Sparse>

#include "appfab/core/error.h"
#include "appfab/lens/design.h"
#include "appfab/lens/texture.h"

namespace appfab::lens {

void UniversalOptions::validate() const {
  require(subdivisions >= 1 && subdivisions <= 4, "subdivisions", subdivisions,
          "must be in [1, 4] (FPT scale 1/k >= 0.25)");
  heights.validate();
}

void InpaintOptions::validate() const {
  require(camouflage_rings >= 0 && camouflage_rings <= 1024, "camouflage_rings", camouflage_rings,
          "must be in [0, 1024]");
  require(supersample >= 1 && supersample <= 16, "in-painting supersample", supersample,
          "must be in [1, 16]");
  require(max_iterations >= 1 && max_iterations <= 100000, "in-painting max_iterations", max_iterations,
          "must be in [1, 100000]");
  require(std::isfinite(tolerance) && tolerance > 0, "in-painting tolerance", tolerance, "must be > 0");
  TextureOptions t;
  t.window_px = texture_window_px;
  t.validate();
}

namespace {

void require_size(const ImageF& img, int w, int h, const char* what) {
  if (img.empty()) return;
  require(img.width == w && img.height == h, std::string(what) + " is " + std::to_string(img.width) + "x" +
                                                 std::to_string(img.height) + ", the source is " +
                                                 std::to_string(w) + "x" + std::to_string(h) +
                                                 ": they must be the same size");
}

// The sub-region grid over the source image: whole sub-regions only.
struct RegionGrid {
  int first_u = 0, first_v = 0, nu = 0, nv = 0;
  double side_mm = 0;
};

RegionGrid region_grid(const LensSetup& setup, const SourcePlacement& place, int k) {
  RegionGrid g;
  g.side_mm = setup.facet_mm() / k;
  const double eps = 1e-9 * setup.lens_mm;
  // u from the lens's left edge (x = 0); the source spans [x0, x0 + width].
  g.first_u = static_cast<int>(std::ceil((place.x0_mm - eps) / g.side_mm));
  const int last_u = static_cast<int>(std::floor((place.x0_mm + place.width_mm() + eps) / g.side_mm)) - 1;
  // v from the lens's top edge (y = L); the source spans [y_top − height, y_top].
  g.first_v = static_cast<int>(std::ceil((setup.lens_mm - place.y_top_mm - eps) / g.side_mm));
  const int last_v =
      static_cast<int>(std::floor((setup.lens_mm - place.y_top_mm + place.height_mm() + eps) / g.side_mm)) -
      1;
  g.nu = std::max(0, last_u - g.first_u + 1);
  g.nv = std::max(0, last_v - g.first_v + 1);
  return g;
}

}  // namespace

UniversalMap throw_darts(const LensSetup& setup, int source_width_px, int source_height_px,
                         const ImageF& mask, const UniversalOptions& options) {
  setup.validate();
  options.validate();
  const SourcePlacement place = place_source(setup, source_width_px, source_height_px);
  require_size(mask, source_width_px, source_height_px, "the mask");
  const int n = setup.facets, k = options.subdivisions;
  const RegionGrid grid = region_grid(setup, place, k);
  require(grid.nu > 0 && grid.nv > 0, "universal lens: the source image holds no whole sub-region");
  UniversalMap m;
  m.facets = n;
  m.subdivisions = k;
  m.regions_x = grid.nu;
  m.regions_y = grid.nv;
  m.first_u = grid.first_u;
  m.first_v = grid.first_v;
  m.region_mm = grid.side_mm;
  const std::size_t nr = static_cast<std::size_t>(grid.nu) * grid.nv;
  // A sub-region is reserved when a mask pixel > 0.5 meets it (its square overlaps the region).
  std::vector<std::uint8_t> blocked(nr, 0);
  if (!mask.empty()) {
    for (int r = 0; r < mask.height; ++r)
      for (int c = 0; c < mask.width; ++c) {
        if (!(mask.data[static_cast<std::size_t>(r) * mask.width + c] > 0.5f)) continue;
        const double x0 = place.x0_mm + c * place.pitch_mm, x1 = x0 + place.pitch_mm;
        const double yt = place.y_top_mm - r * place.pitch_mm, yb = yt - place.pitch_mm;
        const int u0 = static_cast<int>(std::floor(x0 / grid.side_mm)) - grid.first_u;
        const int u1 = static_cast<int>(std::ceil(x1 / grid.side_mm)) - 1 - grid.first_u;
        const int v0 = static_cast<int>(std::floor((setup.lens_mm - yt) / grid.side_mm)) - grid.first_v;
        const int v1 = static_cast<int>(std::ceil((setup.lens_mm - yb) / grid.side_mm)) - 1 - grid.first_v;
        for (int v = std::max(0, v0); v <= std::min(grid.nv - 1, v1); ++v)
          for (int u = std::max(0, u0); u <= std::min(grid.nu - 1, u1); ++u)
            blocked[static_cast<std::size_t>(v) * grid.nu + u] = 1;
      }
  }
  const double half_window_mm = 0.5 * setup.search_fraction * place.width_mm();
  const Vec3 eye = eye_position(setup);
  std::vector<int> order(static_cast<std::size_t>(n) * n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(options.seed);
  // Fisher–Yates with the engine's raw output (std::shuffle's distribution is not fixed by the standard).
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
  std::vector<std::uint8_t> used(nr, 0);
  m.fpts.assign(order.size(), Fpt{});
  m.region.assign(order.size(), -1);
  m.fewest_candidates = static_cast<int>(nr);
  std::vector<int> cand;
  for (const int f : order) {
    const int i = f % n, j = f / n;
    double xc, yc;
    facet_centre(setup, i, j, &xc, &yc);
    const int u_lo =
        std::max(0, static_cast<int>(std::floor((xc - half_window_mm) / grid.side_mm - 0.5)) - grid.first_u);
    const int u_hi = std::min(
        grid.nu - 1, static_cast<int>(std::ceil((xc + half_window_mm) / grid.side_mm - 0.5)) - grid.first_u);
    const double yd = setup.lens_mm - yc;  // distance from the top
    const int v_lo =
        std::max(0, static_cast<int>(std::floor((yd - half_window_mm) / grid.side_mm - 0.5)) - grid.first_v);
    const int v_hi = std::min(
        grid.nv - 1, static_cast<int>(std::ceil((yd + half_window_mm) / grid.side_mm - 0.5)) - grid.first_v);
    cand.clear();
    for (int v = v_lo; v <= v_hi; ++v)
      for (int u = u_lo; u <= u_hi; ++u) {
        const std::size_t idx = static_cast<std::size_t>(v) * grid.nu + u;
        if (used[idx] || blocked[idx]) continue;
        const double qx = (u + grid.first_u + 0.5) * grid.side_mm;
        const double qy = setup.lens_mm - (v + grid.first_v + 0.5) * grid.side_mm;
        if (std::abs(qx - xc) > half_window_mm + 1e-9 || std::abs(qy - yc) > half_window_mm + 1e-9) continue;
        Vec3 nn;
        if (!facet_normal(eye, Vec3(xc, yc, setup.base_thickness_mm), qx, qy, setup, &nn) ||
            !facet_normal(eye, Vec3(xc, yc, setup.max_thickness_mm), qx, qy, setup, &nn))
          continue;
        cand.push_back(static_cast<int>(idx));
      }
    if (cand.empty())
      throw Error(ErrorCode::kNumerical,
                  "facet (" + std::to_string(i) + ", " + std::to_string(j) +
                      "): no free sub-region within reach for the dart (search_fraction = " +
                      std::to_string(setup.search_fraction) + ", subdivisions = " + std::to_string(k) +
                      "; widen the search window, subdivide more, or reserve less of the source)");
    m.fewest_candidates = std::min(m.fewest_candidates, static_cast<int>(cand.size()));
    const int pick = cand[static_cast<std::size_t>(rng() % cand.size())];
    used[static_cast<std::size_t>(pick)] = 1;
    const int u = pick % grid.nu + grid.first_u, v = pick / grid.nu + grid.first_v;
    Fpt fpt;
    fpt.qx_mm = static_cast<float>((u + 0.5) * grid.side_mm);
    fpt.qy_mm = static_cast<float>(setup.lens_mm - (v + 0.5) * grid.side_mm);
    fpt.scale = static_cast<float>(1.0 / k);
    fpt.score = 0;
    m.fpts[static_cast<std::size_t>(f)] = fpt;
    m.region[static_cast<std::size_t>(f)] = pick;
  }
  return m;
}

UniversalLens design_universal(const LensSetup& setup, int source_width_px, int source_height_px,
                               const ImageF& mask, const UniversalOptions& options) {
  UniversalLens u;
  u.map = throw_darts(setup, source_width_px, source_height_px, mask, options);
  const int n = setup.facets;
  const std::size_t nf = static_cast<std::size_t>(n) * n;
  u.facet_heights_mm.assign(nf, setup.base_thickness_mm);
  u.facet_normals.assign(nf, Vec3(0, 0, 1));
  // §4.4.3: orientation ⇄ height optimisation until the largest height change is below tolerance.
  u.heights = orient_and_integrate(setup, u.map.fpts, &u.facet_heights_mm, &u.facet_normals, options.heights);
  u.surface =
      build_microfacet_surface(setup, u.map.fpts, u.facet_heights_mm, u.facet_normals, options.heights);
  if (u.surface.max_z() > setup.max_thickness_mm)
    throw Error(ErrorCode::kInvalidArgument,
                "max_thickness_mm = " + std::to_string(setup.max_thickness_mm) +
                    ": the universal lens needs " + std::to_string(u.surface.max_z()) +
                    " mm (raise it, lower base_thickness_mm, or narrow search_fraction)");
  return u;
}

namespace {

double bilinear_gray(const ImageF& img, double col, double row) {
  const double c = std::clamp(col, 0.0, img.width - 1.0), r = std::clamp(row, 0.0, img.height - 1.0);
  const int c0 = std::min(static_cast<int>(c), img.width - 2 < 0 ? 0 : img.width - 2);
  const int r0 = std::min(static_cast<int>(r), img.height - 2 < 0 ? 0 : img.height - 2);
  const int c1 = std::min(c0 + 1, img.width - 1), r1 = std::min(r0 + 1, img.height - 1);
  const double fc = c - c0, fr = r - r0;
  auto px = [&](int x, int y) {
    return static_cast<double>(img.data[static_cast<std::size_t>(y) * img.width + x]);
  };
  return (1 - fr) * ((1 - fc) * px(c0, r0) + fc * px(c1, r0)) +
         fr * ((1 - fc) * px(c0, r1) + fc * px(c1, r1));
}

}  // namespace

InpaintResult inpaint_source(const UniversalLens& lens, int source_width_px, int source_height_px,
                             const ImageF& target, const ImageF& background, const ImageF& mask,
                             const ImageF& exemplar, const InpaintOptions& options) {
  options.validate();
  const LensSetup& setup = lens.surface.setup;
  setup.validate();
  require(!target.empty() && target.channels == 1,
          "inpaint_source: the target must be a non-empty gray image");
  require(target.width >= setup.facets && target.height >= setup.facets, "target width", target.width,
          "must be at least the facet count N");
  require_size(background, source_width_px, source_height_px, "the background");
  require_size(mask, source_width_px, source_height_px, "the mask");
  require(background.empty() || background.channels == 1, "inpaint_source: the background must be gray");
  const SourcePlacement place = place_source(setup, source_width_px, source_height_px);
  const UniversalMap& m = lens.map;
  const int n = setup.facets, k = m.subdivisions;
  const double L = setup.lens_mm;
  const Vec3 eye = eye_position(setup);
  const std::size_t np = static_cast<std::size_t>(source_width_px) * source_height_px;
  InpaintResult res;
  res.source = background.empty() ? ImageF(source_width_px, source_height_px, 1, 1.0f) : background;
  res.role.assign(np, 0);
  if (!mask.empty())
    for (std::size_t p = 0; p < np; ++p)
      if (mask.data[p] > 0.5f) res.role[p] = 2;
  // The facet of each used sub-region.
  std::vector<int> owner(static_cast<std::size_t>(m.regions_x) * m.regions_y, -1);
  for (std::size_t f = 0; f < m.region.size(); ++f)
    owner[static_cast<std::size_t>(m.region[f])] = static_cast<int>(f);
  auto region_of = [&](int c, int r, int* u, int* v) {
    const double x = place.x0_mm + (c + 0.5) * place.pitch_mm,
                 yd = L - (place.y_top_mm - (r + 0.5) * place.pitch_mm);
    *u = static_cast<int>(std::floor(x / m.region_mm)) - m.first_u;
    *v = static_cast<int>(std::floor(yd / m.region_mm)) - m.first_v;
    return *u >= 0 && *v >= 0 && *u < m.regions_x && *v < m.regions_y;
  };
  // Free pixels: those of used sub-regions, not reserved.
  std::vector<int> var(np, -1);
  int nvar = 0;
  for (int r = 0; r < source_height_px; ++r)
    for (int c = 0; c < source_width_px; ++c) {
      const std::size_t p = static_cast<std::size_t>(r) * source_width_px + c;
      int u, v;
      if (res.role[p] == 2 || !region_of(c, r, &u, &v)) continue;
      if (owner[static_cast<std::size_t>(v) * m.regions_x + u] < 0) continue;
      var[p] = nvar++;
      res.role[p] = 1;
    }
  // The simulator's rays (simulate.h: supersample² per view pixel of a target-sized view, bilinear
  // source lookups) as a sparse linear map view = A·source; the free pixels solve
  // min ‖A_free·s − (t − A_fixed·s_fixed)‖² (Eigen's LeastSquaresConjugateGradient).
  const int vw = target.width, vh = target.height, ks = options.supersample;
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(vw) * vh);
  for (int v = 0; v < vh; ++v)
    for (int u = 0; u < vw; ++u) {
      const Eigen::Index row = static_cast<Eigen::Index>(v) * vw + u;
      double fixed = 0;
      for (int sy = 0; sy < ks; ++sy)
        for (int sx = 0; sx < ks; ++sx) {
          const double x = (u + (sx + 0.5) / ks) * L / vw, y = L - (v + (sy + 0.5) / ks) * L / vh;
          const Vec3 p3(x, y, lens.surface.height_at(x, y));
          double qx, qy, tr;
          if (!trace_to_source(eye, p3, lens.surface.normal_at(x, y), setup, false, &qx, &qy, &tr)) continue;
          const double col = place.col_of(qx), row_px = place.row_of(qy);
          const int c0 = static_cast<int>(std::floor(col)), r0 = static_cast<int>(std::floor(row_px));
          const double fc = col - c0, fr = row_px - r0;
          for (int t = 0; t < 4; ++t) {
            const int cc = c0 + (t & 1), rr = r0 + (t >> 1);
            if (cc < 0 || rr < 0 || cc >= source_width_px || rr >= source_height_px) continue;
            const double w = ((t & 1) ? fc : 1 - fc) * ((t >> 1) ? fr : 1 - fr) / (ks * ks);
            if (w == 0) continue;
            const std::size_t p = static_cast<std::size_t>(rr) * source_width_px + cc;
            if (var[p] >= 0)
              trip.emplace_back(row, var[p], w);
            else
              fixed += w * res.source.data[p];
          }
        }
      rhs[row] = target.data[static_cast<std::size_t>(row)] - fixed;
    }
  if (nvar > 0) {
    Eigen::SparseMatrix<double> A(static_cast<Eigen::Index>(vw) * vh, nvar);
    A.setFromTriplets(trip.begin(), trip.end());
    // Start from the target seen through the affine map (a pixel no ray reaches keeps it).
    Eigen::VectorXd x0(nvar);
    for (int r = 0; r < source_height_px; ++r)
      for (int c = 0; c < source_width_px; ++c) {
        const std::size_t p = static_cast<std::size_t>(r) * source_width_px + c;
        if (var[p] < 0) continue;
        int u, v;
        region_of(c, r, &u, &v);
        const int f = owner[static_cast<std::size_t>(v) * m.regions_x + u];
        const Fpt& fpt = m.fpts[static_cast<std::size_t>(f)];
        double xc, yc;
        facet_centre(setup, f % n, f / n, &xc, &yc);
        const double qx = place.x0_mm + (c + 0.5) * place.pitch_mm,
                     qy = place.y_top_mm - (r + 0.5) * place.pitch_mm;
        const double x = xc + (qx - fpt.qx_mm) * k, y = yc + (qy - fpt.qy_mm) * k;
        x0[var[p]] = bilinear_gray(target, x / L * vw - 0.5, (L - y) / L * vh - 0.5);
      }
    // SIRT (simultaneous iterative reconstruction; Gilbert 1972), projected onto [0, 1]:
    // s ← clamp(s + C·Aᵀ·R·(t − A·s)), R and C the inverse row and column sums of A. Stable where
    // a source pixel is seen from several places (it moves to the weighted mean of their targets).
    const Eigen::VectorXd row_sum = A * Eigen::VectorXd::Ones(nvar);
    const Eigen::VectorXd col_sum = A.transpose() * Eigen::VectorXd::Ones(A.rows());
    Eigen::VectorXd R = row_sum, C = col_sum;
    for (Eigen::Index i = 0; i < R.size(); ++i) R[i] = R[i] > 1e-12 ? 1.0 / R[i] : 0.0;
    for (Eigen::Index i = 0; i < C.size(); ++i) C[i] = C[i] > 1e-12 ? 1.0 / C[i] : 0.0;
    Eigen::VectorXd sol = x0;
    const double norm_t = std::max(1e-12, rhs.norm());
    for (int it = 0; it < options.max_iterations; ++it) {
      const Eigen::VectorXd resid = rhs - A * sol;
      res.relative_error = resid.norm() / norm_t;
      res.iterations = it;
      if (res.relative_error < options.tolerance) break;
      sol += (C.array() * (A.transpose() * (R.array() * resid.array()).matrix()).array()).matrix();
      sol = sol.cwiseMax(0.0).cwiseMin(1.0);
      res.iterations = it + 1;
    }
    for (std::size_t p = 0; p < np; ++p)
      if (var[p] >= 0)
        res.source.data[p] = static_cast<float>(std::clamp(sol[var[p]], 0.0, 1.0));  // printable
  }
  // Camouflage: unused sub-regions within camouflage_rings of a used one (§4.4.2).
  if (options.camouflage_rings > 0) {
    const int R = options.camouflage_rings;
    std::vector<std::uint8_t> near(owner.size(), 0);
    for (int v = 0; v < m.regions_y; ++v)
      for (int u = 0; u < m.regions_x; ++u) {
        if (owner[static_cast<std::size_t>(v) * m.regions_x + u] >= 0) continue;
        for (int dv = -R; dv <= R && !near[static_cast<std::size_t>(v) * m.regions_x + u]; ++dv)
          for (int du = -R; du <= R; ++du) {
            const int uu = u + du, vv = v + dv;
            if (uu < 0 || vv < 0 || uu >= m.regions_x || vv >= m.regions_y) continue;
            if (owner[static_cast<std::size_t>(vv) * m.regions_x + uu] >= 0) {
              near[static_cast<std::size_t>(v) * m.regions_x + u] = 1;
              break;
            }
          }
      }
    std::vector<std::uint8_t> fill(np, 0);
    bool any = false;
    for (int r = 0; r < source_height_px; ++r)
      for (int c = 0; c < source_width_px; ++c) {
        const std::size_t p = static_cast<std::size_t>(r) * source_width_px + c;
        int u, v;
        if (res.role[p] != 0 || !region_of(c, r, &u, &v)) continue;
        if (near[static_cast<std::size_t>(v) * m.regions_x + u]) fill[p] = 1, any = true;
      }
    if (any) {
      TextureOptions to;
      to.window_px = options.texture_window_px;
      to.seed = options.seed;
      // The synthesis compares windows over the in-painted pixels only; the background and the
      // reserved pixels are neither compared nor filled.
      ImageF work = res.source;
      std::vector<std::uint8_t> synth_fill(np);
      for (std::size_t p = 0; p < np; ++p) synth_fill[p] = res.role[p] == 1 ? 0 : (fill[p] ? 1 : 2);
      if (exemplar.empty()) {
        std::vector<std::uint8_t> valid(np);
        for (std::size_t p = 0; p < np; ++p) valid[p] = res.role[p] == 1;
        const ImageF snapshot = res.source;
        synthesize_texture(&work, synth_fill, snapshot, valid, true, to);
      } else {
        require(exemplar.channels == 1, "inpaint_source: the camouflage exemplar must be gray");
        synthesize_texture(&work, synth_fill, exemplar, {}, false, to);
      }
      for (std::size_t p = 0; p < np; ++p)
        if (fill[p]) {
          res.source.data[p] = work.data[p];
          res.role[p] = 3;
        }
    }
  }
  return res;
}

std::vector<long> coverage_histogram(const LensSetup& setup, int source_width_px, int source_height_px,
                                     const std::vector<Fpt>& chosen) {
  const std::vector<int> count = patch_coverage(setup, source_width_px, source_height_px, chosen);
  int mx = 0;
  for (int c : count) mx = std::max(mx, c);
  std::vector<long> h(static_cast<std::size_t>(mx) + 1, 0);
  for (int c : count) ++h[static_cast<std::size_t>(c)];
  return h;
}

}  // namespace appfab::lens
