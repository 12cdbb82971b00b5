#include "appfab/lens/rough.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "appfab/lens/simulate.h"

namespace appfab::lens {
namespace {

// ∫ f(θ, φ) dω over the upper hemisphere with θ = atan(α·tan u) (dense near the peak).
template <class F>
double hemisphere(double alpha, F f) {
  const int nu = 4000, nphi = 64;
  double sum = 0;
  for (int i = 0; i < nu; ++i) {
    const double u = (i + 0.5) / nu * 0.5 * std::numbers::pi, du = 0.5 * std::numbers::pi / nu;
    const double t = alpha * std::tan(u), theta = std::atan(t);
    const double dtheta = alpha / (std::cos(u) * std::cos(u)) / (1 + t * t) * du;
    for (int k = 0; k < nphi; ++k) {
      const double phi = (k + 0.5) / nphi * 2 * std::numbers::pi;
      sum += f(theta, phi) * std::sin(theta) * dtheta * (2 * std::numbers::pi / nphi);
    }
  }
  return sum;
}

// Walter et al. 2007 §3.1: the projected microfacet area is the macro area, ∫ D(m)(m·n) dω_m = 1.
TEST(Ggx, DistributionIsNormalised) {
  for (double alpha : {0.01, 0.05, 0.1, 0.5}) {
    const double v =
        hemisphere(alpha, [&](double th, double) { return ggx_d(std::cos(th), alpha) * std::cos(th); });
    EXPECT_NEAR(v, 1.0, 1e-4) << "alpha " << alpha;
  }
}

// Smith masking: the projected visible microfacet area is the projected macro area,
// ∫ G1(v, m) max(0, v·m) D(m) dω_m = v·n (Heitz 2014, "Understanding the masking-shadowing
// function in microfacet-based BRDFs", eq. 2), for every view direction v.
TEST(Ggx, MaskingConservesProjectedArea) {
  for (double alpha : {0.05, 0.3}) {
    for (double tv : {0.0, 0.4, 1.0, 1.3}) {
      const Vec3 v(std::sin(tv), 0, std::cos(tv));
      const double got = hemisphere(alpha, [&](double th, double phi) {
        const Vec3 m(std::sin(th) * std::cos(phi), std::sin(th) * std::sin(phi), std::cos(th));
        return ggx_g1(v.z(), v.dot(m), alpha) * std::max(0.0, v.dot(m)) * ggx_d(m.z(), alpha);
      });
      EXPECT_NEAR(got, v.z(), 2e-3) << "alpha " << alpha << " theta_v " << tv;
    }
  }
}

// The sampled θ_m follow the GGX slope distribution: P(θ_m ≤ θ) = tan²θ / (α² + tan²θ) (the
// integral of D cos θ_m, Walter et al. eq. 35 inverted).
TEST(Ggx, SamplingFollowsTheDistribution) {
  const double alpha = 0.1;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 200000;
  const Vec3 nrm = Vec3(0.3, -0.2, 1).normalized();
  std::vector<double> th;
  for (int i = 0; i < n; ++i)
    th.push_back(std::acos(std::clamp(sample_ggx_normal(nrm, alpha, u(rng), u(rng)).dot(nrm), -1.0, 1.0)));
  for (double q : {0.02, 0.05, 0.1, 0.2, 0.4}) {
    long below = 0;
    for (double t : th) below += t <= q;
    const double cdf = std::tan(q) * std::tan(q) / (alpha * alpha + std::tan(q) * std::tan(q));
    EXPECT_NEAR(static_cast<double>(below) / n, cdf, 0.005) << q;
  }
}

TEST(Ggx, SmoothLimitIsSnell) {
  const Vec3 d = Vec3(0.2, 0.1, -1).normalized(), n = Vec3(-0.3, 0.1, 1).normalized();
  Vec3 ts, tr;
  ASSERT_TRUE(refract(d, n, 1.0, 1.49, &ts));
  double w;
  ASSERT_TRUE(rough_refract(d, n, 1e-6, 1.0, 1.49, 0.7, 0.3, false, &tr, &w));
  EXPECT_LT((tr - ts).norm(), 1e-5);
  EXPECT_NEAR(w, 1.0, 1e-5);
}

// The simulator: α = 0 is the smooth view; roughness blurs the view of a lens more as α grows.
TEST(Ggx, RougherLensesDegradeTheView) {
  LensSetup s;
  s.facets = 4;
  s.microfacets = 2;
  const LensSurface flat(s, 20.0f);
  ImageF src(48, 48, 1);
  for (int r = 0; r < 48; ++r)
    for (int c = 0; c < 48; ++c) src.at(c, r) = ((c + r) % 2) ? 1.0f : 0.0f;
  SimulateOptions so;
  so.width_px = so.height_px = 48;
  const ImageF smooth = simulate_view(flat, src, so).view;
  so.roughness_alpha = 0;
  EXPECT_EQ(simulate_view(flat, src, so).view.data, smooth.data);
  so.rough_samples = 32;
  double last = INFINITY;
  for (double a : {0.01, 0.05, 0.1}) {
    so.roughness_alpha = a;
    const double p = psnr_db(simulate_view(flat, src, so).view, smooth);
    std::printf("alpha %.2f: PSNR %.2f dB against the smooth view\n", a, p);
    EXPECT_LT(p, last) << a;
    last = p;
  }
  EXPECT_LT(last, 28.0);  // α = 0.1 blurs the one-pixel checks
  so.threads = 1;
  const ImageF one = simulate_view(flat, src, so).view;
  so.threads = 2;
  EXPECT_EQ(simulate_view(flat, src, so).view.data, one.data);
}

}  // namespace
}  // namespace appfab::lens
