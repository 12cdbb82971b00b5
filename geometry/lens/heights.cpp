// Multi-scale height optimisation, spec §4.3.5 (the over-constrained integration of Papas et al. 2011).
#include "appfab/lens/heights.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <thread>

#include "appfab/core/error.h"
#include "appfab/core/parallel.h"
#include "appfab/core/progress.h"

namespace appfab::lens {

void HeightOptions::validate() const {
  require(max_iterations >= 1 && max_iterations <= 1000, "height max_iterations", max_iterations,
          "must be in [1, 1000]");
  require(std::isfinite(tolerance_mm) && tolerance_mm > 0, "height tolerance_mm", tolerance_mm,
          "must be > 0");
  require(micro_iterations >= 1 && micro_iterations <= 100, "micro_iterations", micro_iterations,
          "must be in [1, 100]");
  require(samples_per_facet >= 0 && samples_per_facet <= 64, "samples_per_facet", samples_per_facet,
          "must be in [0, 64] (0: automatic)");
  require(std::isfinite(transition_fraction) && transition_fraction >= 0 && transition_fraction <= 0.5,
          "transition_fraction", transition_fraction, "must be in [0, 0.5] (0: the default)");
}

void facet_centre(const LensSetup& setup, int i, int j, double* x_mm, double* y_mm) {
  const double d = setup.facet_mm();
  *x_mm = (i + 0.5) * d;
  *y_mm = setup.lens_mm - (j + 0.5) * d;
}

namespace {

using SpMat = Eigen::SparseMatrix<double>;
// Least squares over "z[b] − z[a] = rhs" equations on a connected graph with `nodes` nodes. The extra
// equation z[0] = 0 removes the free constant without changing the optimum (a constant shift
// satisfies it at no cost), the solution is then shifted to the requested mean. The normal-equation
// matrix (graph Laplacian + e0·e0ᵀ) depends on the graph only: factor once.
class EdgeSolver {
 public:
  EdgeSolver(int nodes, std::vector<std::pair<int, int>> edges) : nodes_(nodes), edges_(std::move(edges)) {
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(edges_.size() * 4 + nodes);
    for (auto [a, b] : edges_) {
      trip.emplace_back(a, a, 1.0);
      trip.emplace_back(b, b, 1.0);
      trip.emplace_back(a, b, -1.0);
      trip.emplace_back(b, a, -1.0);
    }
    trip.emplace_back(0, 0, 1.0);
    SpMat m(nodes, nodes);
    m.setFromTriplets(trip.begin(), trip.end());
    solver_.compute(m);
    if (solver_.info() != Eigen::Success)
      throw Error(ErrorCode::kNumerical, "height solve: factorisation failed");
  }
  // rhs[e] for edge e; returns z with mean(z) = mean.
  Eigen::VectorXd solve(const std::vector<double>& rhs, double mean) const {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(nodes_);
    for (std::size_t e = 0; e < edges_.size(); ++e) {
      b[edges_[e].second] += rhs[e];
      b[edges_[e].first] -= rhs[e];
    }
    Eigen::VectorXd z = solver_.solve(b);
    if (solver_.info() != Eigen::Success || !z.allFinite())
      throw Error(ErrorCode::kNumerical, "height solve: back-substitution failed");
    z.array() += mean - z.mean();
    return z;
  }
  const std::vector<std::pair<int, int>>& edges() const { return edges_; }

 private:
  int nodes_;
  std::vector<std::pair<int, int>> edges_;
  Eigen::SimplicialLDLT<SpMat> solver_;
};

std::vector<std::pair<int, int>> facet_edges(int n) {
  std::vector<std::pair<int, int>> e;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (i + 1 < n) e.emplace_back(j * n + i, j * n + i + 1);
      if (j + 1 < n) e.emplace_back(j * n + i, (j + 1) * n + i);
    }
  return e;
}

// Edge equations of the facet planes: h_g − h_f = (p_f + p_g)·Δ/2 across x, −(q_f + q_g)·Δ/2 down
// a row (rows run towards smaller y); p = ∂z/∂x = −n_x/n_z, q = ∂z/∂y = −n_y/n_z.
std::vector<double> facet_rhs(double d, const std::vector<Vec3>& normals,
                              const std::vector<std::pair<int, int>>& edges) {
  std::vector<double> rhs(edges.size());
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const Vec3& a = normals[static_cast<std::size_t>(edges[e].first)];
    const Vec3& b = normals[static_cast<std::size_t>(edges[e].second)];
    const bool across_x = edges[e].second == edges[e].first + 1;  // a column edge jumps by n ≥ 2
    if (across_x) {
      rhs[e] = (-a.x() / a.z() - b.x() / b.z()) * d / 2;
    } else {
      rhs[e] = (a.y() / a.z() + b.y() / b.z()) * d / 2;
    }
  }
  return rhs;
}

double lowest_corner(int n, double d, const std::vector<double>& h, const std::vector<Vec3>& normals) {
  double lo = INFINITY;
  for (std::size_t f = 0; f < static_cast<std::size_t>(n) * n; ++f) {
    const double p = std::abs(normals[f].x() / normals[f].z()), q = std::abs(normals[f].y() / normals[f].z());
    lo = std::min(lo, h[f] - (p + q) * d / 2);
  }
  return lo;
}

}  // namespace

std::vector<double> integrate_facet_heights(int n, double facet_mm, const std::vector<Vec3>& normals,
                                            double mean_height_mm) {
  require(n >= 1 && normals.size() == static_cast<std::size_t>(n) * n,
          "integrate_facet_heights: N² normals needed");
  if (n == 1) return {mean_height_mm};
  EdgeSolver solver(n * n, facet_edges(n));
  Eigen::VectorXd z = solver.solve(facet_rhs(facet_mm, normals, solver.edges()), mean_height_mm);
  return std::vector<double>(z.data(), z.data() + z.size());
}

HeightSummary orient_and_integrate(const LensSetup& setup, const std::vector<Fpt>& chosen,
                                   std::vector<double>* heights_mm, std::vector<Vec3>* normals,
                                   const HeightOptions& options) {
  setup.validate();
  options.validate();
  const int n = setup.facets;
  const std::size_t nf = static_cast<std::size_t>(n) * n;
  require(chosen.size() == nf && heights_mm->size() == nf && normals->size() == nf,
          "orient_and_integrate: N² FPTs, heights and normals needed");
  const double d = setup.facet_mm();
  const Vec3 eye = eye_position(setup);
  HeightSummary s;
  std::unique_ptr<EdgeSolver> solver;
  if (n > 1) solver = std::make_unique<EdgeSolver>(n * n, facet_edges(n));
  Progress progress("lens: orientation/height iterations",
                    static_cast<std::uint64_t>(options.max_iterations));
  for (int it = 0; it < options.max_iterations; ++it) {
    // facet orientation (§4.3.3) at the current heights
    for (std::size_t f = 0; f < nf; ++f) {
      double xc, yc;
      facet_centre(setup, static_cast<int>(f % n), static_cast<int>(f / n), &xc, &yc);
      if (!facet_normal(eye, Vec3(xc, yc, (*heights_mm)[f]), chosen[f].qx_mm, chosen[f].qy_mm, setup,
                        &(*normals)[f]))
        throw Error(ErrorCode::kNumerical, "facet (" + std::to_string(f % n) + ", " + std::to_string(f / n) +
                                               "): its patch became unreachable at height " +
                                               std::to_string((*heights_mm)[f]) + " mm");
    }
    std::vector<double> h(nf, 0.0);
    if (solver) {
      Eigen::VectorXd z = solver->solve(facet_rhs(d, *normals, solver->edges()), 0.0);
      h.assign(z.data(), z.data() + z.size());
    }
    const double shift = setup.base_thickness_mm - lowest_corner(n, d, h, *normals);
    double change = 0;
    for (std::size_t f = 0; f < nf; ++f) {
      h[f] += shift;
      change = std::max(change, std::abs(h[f] - (*heights_mm)[f]));
    }
    *heights_mm = h;
    s.iterations = it + 1;
    s.last_change_mm = change;
    progress.advance();
    if (change < options.tolerance_mm) {
      s.converged = true;
      break;
    }
  }
  progress.finish();
  return s;
}

LensSurface build_microfacet_surface(const LensSetup& setup, const std::vector<Fpt>& chosen,
                                     const std::vector<double>& heights_mm, const std::vector<Vec3>& normals,
                                     const HeightOptions& options) {
  setup.validate();
  options.validate();
  const int n = setup.facets, m = setup.microfacets;
  const std::size_t nf = static_cast<std::size_t>(n) * n;
  require(chosen.size() == nf && heights_mm.size() == nf && normals.size() == nf,
          "build_microfacet_surface: N² FPTs, heights and normals needed");
  const double d = setup.facet_mm(), delta = setup.microfacet_mm();
  const Vec3 eye = eye_position(setup);
  const int q = options.samples_per_facet > 0 ? options.samples_per_facet : std::max(2, m);
  LensSurface surf(setup, 0.0f, q,
                   options.transition_fraction > 0 ? options.transition_fraction : kTransitionFraction);

  // The local system: (m+1)² corners, one equation per cell edge per cell (shared edges twice).
  const int local_n = (m + 1) * (m + 1);
  auto lv = [m](int a, int b) { return b * (m + 1) + a; };
  std::vector<std::pair<int, int>> edges;
  for (int b = 0; b < m; ++b)
    for (int a = 0; a < m; ++a) {
      edges.emplace_back(lv(a, b), lv(a + 1, b));          // top edge:    +p·δ
      edges.emplace_back(lv(a, b + 1), lv(a + 1, b + 1));  // bottom edge: +p·δ
      edges.emplace_back(lv(a, b), lv(a, b + 1));          // left edge:   −q·δ
      edges.emplace_back(lv(a + 1, b), lv(a + 1, b + 1));  // right edge:  −q·δ
    }
  const EdgeSolver local(local_n, edges);
  Progress progress("lens: micro-facets", static_cast<std::uint64_t>(nf));
  std::atomic<std::size_t> next{0};
  auto worker = [&]() {
    std::vector<double> rhs(edges.size());
    std::vector<double> zc(static_cast<std::size_t>(local_n));
    for (std::size_t f; (f = next.fetch_add(1)) < nf;) {
      const int fi = static_cast<int>(f % n), fj = static_cast<int>(f / n);
      double xc, yc;
      facet_centre(setup, fi, fj, &xc, &yc);
      const double p0 = -normals[f].x() / normals[f].z(), q0 = -normals[f].y() / normals[f].z();
      for (int b = 0; b <= m; ++b)  // start from the facet's plane
        for (int a = 0; a <= m; ++a)
          zc[lv(a, b)] = heights_mm[f] + p0 * (-d / 2 + a * delta) + q0 * (d / 2 - b * delta);
      const float s = chosen[f].scale;
      // Nested iteration (§4.3.5): orient each micro-facet at its current centre height, re-solve.
      for (int it = 0; it < options.micro_iterations; ++it) {
        std::size_t e = 0;
        for (int b = 0; b < m; ++b)
          for (int a = 0; a < m; ++a) {
            const double cx = xc - d / 2 + (a + 0.5) * delta, cy = yc + d / 2 - (b + 0.5) * delta;
            const double cz =
                0.25 * (zc[lv(a, b)] + zc[lv(a + 1, b)] + zc[lv(a, b + 1)] + zc[lv(a + 1, b + 1)]);
            const double qx = chosen[f].qx_mm + s * (cx - xc), qy = chosen[f].qy_mm + s * (cy - yc);
            Vec3 nn;
            if (!facet_normal(eye, Vec3(cx, cy, cz), qx, qy, setup, &nn)) nn = normals[f];  // unreachable
            const double p = -nn.x() / nn.z(), qq = -nn.y() / nn.z();
            rhs[e++] = p * delta;
            rhs[e++] = p * delta;
            rhs[e++] = -qq * delta;
            rhs[e++] = -qq * delta;
          }
        const Eigen::VectorXd z = local.solve(rhs, heights_mm[f]);
        for (int v = 0; v < local_n; ++v) zc[v] = z[v];
      }
      // The facet's q × q samples: bilinear in its corner grid.
      for (int sb = 0; sb < q; ++sb)
        for (int sa = 0; sa < q; ++sa) {
          const double ua = surf.coord_mm(sa) / delta, ub = surf.coord_mm(sb) / delta;  // facet-local
          const int a = std::min(static_cast<int>(ua), m - 1), b = std::min(static_cast<int>(ub), m - 1);
          const double fu = ua - a, fw = ub - b;
          const double zz = (1 - fw) * ((1 - fu) * zc[lv(a, b)] + fu * zc[lv(a + 1, b)]) +
                            fw * ((1 - fu) * zc[lv(a, b + 1)] + fu * zc[lv(a + 1, b + 1)]);
          surf.z(fi * q + sa, fj * q + sb) = static_cast<float>(zz);
        }
      progress.advance();
    }
  };
  run_on_threads(0, worker);
  progress.finish();
  const double shift = setup.base_thickness_mm - surf.min_z();
  for (float& z : surf.z_mm) z = static_cast<float>(z + shift);
  return surf;
}

}  // namespace appfab::lens
