// Grain statistics (grain.h) against geometric optics and closed forms.
#include "appfab/granular/grain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/optics/fresnel.h"
#include "error_of.h"

namespace appfab::granular {
namespace {

// Geometric optics of a dielectric sphere per internal-chord order p (van de Hulst 1957, "Light
// scattering by small particles", §12.2): an incident ray at impact parameter b = sin(theta_i) (b^2
// uniform over the cross-section) refracts to sin(theta_r) = b / n and leaves after p chords deviated by
//   D_0 = pi - 2 theta_i,   D_p = 2 (theta_i - theta_r) + (p - 1) (pi - 2 theta_r)   (p >= 1)
// with energy  eps_0 = R,  eps_p = (1 - R)^2 R^(p-1) e^{-sigma_a 2 r cos(theta_r) p}  (R: unpolarised
// Fresnel at theta_i, the same at every internal interface by reciprocity). cos(scattering angle) =
// cos(D_p). Histogrammed by quadrature over b^2 (midpoints).
std::vector<std::vector<double>> geometric_optics(double n, double sigma_a_per_mm, double radius_mm, int bins,
                                                  int orders) {
  std::vector<std::vector<double>> h(std::size_t(orders), std::vector<double>(std::size_t(bins), 0.0));
  const int m = 400000;
  for (int i = 0; i < m; ++i) {
    const double b = std::sqrt((i + 0.5) / m);
    const double ti = std::asin(b), tr = std::asin(b / n);
    const double R = optics::fresnel_reflectance(1.0, n, std::cos(ti));
    double r_pow = 1;  // R^(p-1)
    for (int p = 0; p < orders; ++p) {
      if (p >= 2) r_pow *= R;
      const double D =
          p == 0 ? std::numbers::pi - 2 * ti : 2 * (ti - tr) + (p - 1) * (std::numbers::pi - 2 * tr);
      const double eps =
          p == 0 ? R
                 : (1 - R) * (1 - R) * r_pow * std::exp(-sigma_a_per_mm * 2 * radius_mm * std::cos(tr) * p);
      const double mu = std::cos(D);
      const std::size_t bin = std::min(std::size_t((mu + 1) * 0.5 * bins), std::size_t(bins - 1));
      h[std::size_t(p)][bin] += eps / m;
    }
  }
  return h;
}

TEST(Grain, SpherePhaseFunctionMatchesGeometricOpticsPerOrder) {
  for (double absorption : {0.0, 2.0}) {
    GrainOptions o;
    o.ior = 1.31;
    o.radius_mm = 0.25;
    o.absorption_per_mm = absorption;
    o.rays = 1000000;
    o.bins = 36;
    const GrainStats s = trace_grain(o);
    EXPECT_EQ(s.hit_probability, 1.0);
    const auto ref = geometric_optics(1.31, absorption, 0.25, 36, 40);
    const double hits = double(s.hits);
    for (int p = 0; p < 4; ++p) {
      double e_ref = 0;
      for (double v : ref[std::size_t(p)]) e_ref += v;
      const double se = std::sqrt(std::max(e_ref * (1 - e_ref), 1e-12) / hits);
      EXPECT_NEAR(s.order_energy[std::size_t(p)], e_ref, 4 * se + 1e-9)
          << "order " << p << " absorption " << absorption;
      for (int b = 0; b < 36; ++b) {
        const double r = ref[std::size_t(p)][std::size_t(b)],
                     got = s.order_phase[std::size_t(p)][std::size_t(b)];
        EXPECT_NEAR(got, r, 5 * std::sqrt(std::max(r, 1.0 / hits) / hits) + 1e-5)
            << "order " << p << " bin " << b << " absorption " << absorption;
      }
    }
    if (absorption == 0) {
      EXPECT_NEAR(s.albedo, 1.0, 1e-12);  // nothing absorbed, nothing trapped in a sphere
    } else {
      EXPECT_LT(s.albedo, 1.0);
    }
    // The mean cosine of all orders (40 by quadrature; bin centres as the table's), normalised by the
    // energy that leaves: geometric optics without diffraction (about 0.78 for ice; diffraction, not
    // part of a packed aggregate's grain statistics, would add a forward peak of equal energy).
    const auto& all = ref;
    double e = 0, gm = 0;
    for (const auto& order : all)
      for (int b = 0; b < 36; ++b)
        e += order[std::size_t(b)], gm += order[std::size_t(b)] * (-1 + (b + 0.5) / 18.0);
    EXPECT_NEAR(s.g, gm / e, 3e-3) << absorption;
    EXPECT_NEAR(s.albedo, e, 3e-3) << absorption;
  }
}

TEST(Grain, ConvexMeshHitProbabilityIsCauchysMeanProjectedArea) {
  // A cube in its bounding sphere: mean projected area = surface / 4 = 1.5 a^2 (Cauchy), bounding
  // radius sqrt(3)/2 a: P_hit = 1.5 / (pi 3/4) = 2 / pi.
  mesh::Solid cube;
  for (int i = 0; i < 8; ++i)
    cube.vertices.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  cube.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  GrainOptions o;
  o.mesh = cube;
  o.rays = 100000;
  const GrainStats s = trace_grain(o);
  EXPECT_NEAR(s.hit_probability, 2 / std::numbers::pi, 3 * s.hit_probability_stderr);
  EXPECT_GT(s.albedo, 0.999);  // no absorption: only rays trapped past 1000 interfaces could be lost
}

TEST(Grain, MediumFromPackingFollowsBothFormulas) {
  GrainStats g;
  g.hit_probability = 0.8;
  g.albedo = 0.99;
  g.phase = PhaseFunction::henyey_greenstein(0.8);
  const Medium point = medium_from_grain(g, 0.5, 0.1, ExtinctionFormula::kPointTheory);
  const Medium voids = medium_from_grain(g, 0.5, 0.1, ExtinctionFormula::kVoidCorrected);
  EXPECT_NEAR(point.sigma_t_per_mm, 3 * 0.5 * 0.8 / (4 * 0.1), 1e-12);
  EXPECT_NEAR(voids.sigma_t_per_mm, point.sigma_t_per_mm / 0.5, 1e-12);
  EXPECT_EQ(point.albedo, 0.99);
  EXPECT_EQ(point.phase.mean_cosine(), 0.8);
}

TEST(Grain, RejectsBadInputs) {
  const auto message = [](const std::function<void()>& f) { return appfab::testing::error_of(f); };
  GrainStats g;
  g.hit_probability = 1;
  EXPECT_NE(
      message([&] { medium_from_grain(g, 0.74, 0.1, ExtinctionFormula::kPointTheory); }).find("packing"),
      std::string::npos);
  GrainOptions o;
  o.absorption_per_mm = -1;
  EXPECT_NE(message([&] { trace_grain(o); }).find("negative absorption"), std::string::npos);
  o.absorption_per_mm = 0;
  o.ior = 1.0;
  EXPECT_NE(message([&] { trace_grain(o); }).find("grain.ior"), std::string::npos);
  o.ior = 1.31;
  mesh::Solid open = icosphere(1, {0, 0, 0}, 1);
  open.faces.pop_back();
  o.mesh = open;
  o.mesh_name = "'open.stl'";
  EXPECT_NE(message([&] { trace_grain(o); }).find("'open.stl': the mesh is not closed"), std::string::npos);
}

}  // namespace
}  // namespace appfab::granular
