// The diffusion switch (diffusion.h, vpt.h): closed forms, the multipole's sampling, and the DA's bias
// against VPT.
#include "appfab/granular/diffusion.h"

#include <gtest/gtest.h>

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <cmath>
#include <limits>
#include <numbers>

#include "appfab/core/error.h"
#include "appfab/granular/vpt.h"
#include "appfab/optics/rng.h"
#include "half_space_oracle.h"

namespace appfab::granular {
namespace {

constexpr double kHalfSpace = std::numeric_limits<double>::infinity();

TEST(DiffusionParams, FollowSection52) {
  const DiffusionParams p = DiffusionParams::from(2.0, 0.99, 0.5);
  EXPECT_DOUBLE_EQ(p.sigma_s_reduced_per_mm, 0.5 * 0.99 * 2.0);
  EXPECT_NEAR(p.sigma_a_per_mm, 0.01 * 2.0, 1e-15);
  EXPECT_NEAR(p.sigma_t_reduced_per_mm, 0.99 + 0.02, 1e-14);
  EXPECT_NEAR(p.albedo_reduced, 0.99 / 1.01, 1e-14);
  EXPECT_NEAR(p.sigma_tr_per_mm, std::sqrt(3 * 0.02 * 1.01), 1e-14);
  EXPECT_NEAR(p.z_b_mm, 2 / (3 * 1.01), 1e-14);
  EXPECT_NEAR(p.d_da_mm, std::min(1 / 1.01, 0.5 / std::sqrt(3 * 0.02 * 1.01)), 1e-14);
  EXPECT_THROW(DiffusionParams::from(1, 1.1, 0), Error);
  EXPECT_THROW(DiffusionParams::from(0, 0.5, 0), Error);
}

double integrate_radially(const auto& f, double rho_max) {
  // 2 pi ∫ f(rho) rho drho in pieces that grow geometrically (the flux is peaked at small rho).
  double sum = 0, lo = 0, hi = 1e-3;
  while (lo < rho_max) {
    hi = std::min(hi, rho_max);
    sum += boost::math::quadrature::gauss_kronrod<double, 31>::integrate(
        [&](double r) { return 2 * std::numbers::pi * r * f(r); }, lo, hi);
    lo = hi;
    hi *= 2;
  }
  return sum;
}

TEST(Monopole, FluxIntegratesToItsClosedFormAndSamplingInvertsTheCdf) {
  for (double sigma : {0.0, 0.05, 1.0, 7.0}) {
    const double h = 0.4;
    const double total = integrate_radially([&](double r) { return monopole_flux(sigma, h, r); }, 1e7);
    EXPECT_NEAR(total, 0.5 * std::exp(-sigma * h), 1e-6) << sigma;
    for (double u : {1e-6, 0.1, 0.5, 0.9, 0.999999}) {
      const double rho = monopole_sample_rho(sigma, h, u);
      const double s = std::hypot(rho, h);
      const double cdf = 1 - (h / s) * std::exp(-sigma * (s - h));
      EXPECT_NEAR(cdf, u, 1e-9 * std::max(1.0, 1 / (1 - u))) << sigma << " " << u;
    }
  }
}

TEST(Multipole, HalfSpaceTotalIsTheDipoleAndSamplingIsUnbiased) {
  const DiffusionParams p = DiffusionParams::from(1.0, 0.99, 0.0);
  const double z = 1.3;
  const Multipole mp(p, z, kHalfSpace);
  const double dipole =
      0.5 * (std::exp(-p.sigma_tr_per_mm * z) + std::exp(-p.sigma_tr_per_mm * (z + 2 * p.z_b_mm)));
  EXPECT_NEAR(mp.total_top(), dipole, 1e-14);
  EXPECT_NEAR(integrate_radially([&](double r) { return mp.top_flux(r); }, 1e6), dipole, 1e-6);
  optics::Rng rng(4, 0);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const DaSample s = mp.sample(rng.uniform(), rng.uniform(), rng.uniform());
    EXPECT_TRUE(s.top);
    sum += s.weight, sum2 += s.weight * s.weight;
  }
  // The proposal is the dipole itself here: every weight is its total (zero variance).
  EXPECT_NEAR(sum / n, dipole, 1e-9);
  EXPECT_NEAR(sum2 / n, dipole * dipole, 1e-9);
}

TEST(Multipole, SlabSplitsAsOneDimensionalDiffusionWithoutAbsorption) {
  // No absorption: the 1-D diffusion solution with extrapolated boundaries at -z_b and d + z_b sends
  // (d + z_b - z) / (d + 2 z_b) of a source at depth z out of the top, the rest out of the bottom.
  const DiffusionParams p = DiffusionParams::from(1.0, 1.0, 0.0);
  const double d = 6, z = 1.5, zb = p.z_b_mm;
  const Multipole mp(p, z, d);
  const double top_exact = (d + zb - z) / (d + 2 * zb);
  optics::Rng rng(5, 0);
  double top = 0, top2 = 0, bottom = 0, bottom2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const DaSample s = mp.sample(rng.uniform(), rng.uniform(), rng.uniform());
    const double wt = s.top ? s.weight : 0, wb = s.top ? 0 : s.weight;
    top += wt, top2 += wt * wt, bottom += wb, bottom2 += wb * wb;
  }
  const double mt = top / n, mb = bottom / n;
  const double st = std::sqrt((top2 / n - mt * mt) / n), sb = std::sqrt((bottom2 / n - mb * mb) / n);
  EXPECT_NEAR(mt, top_exact, 3 * st + 2e-3);
  EXPECT_NEAR(mb, 1 - top_exact, 3 * sb + 2e-3);
  // The profiles by quadrature (inside the radius the images resolve) agree.
  EXPECT_NEAR(integrate_radially([&](double r) { return mp.top_flux(r); }, 20 * d), top_exact, 3e-3);
  EXPECT_NEAR(integrate_radially([&](double r) { return mp.bottom_flux(r); }, 20 * d), 1 - top_exact, 3e-3);
}

// The spec's switch (§5.3–5.4, isotropic source at the vertex) on an isotropically scattering
// half-space against the exact reflectance: within 1 % at albedo >= 0.99, for a fraction of the cost.
TEST(DiffusionSwitch, BiasAtG0IsBelowOnePercentAtHighAlbedo) {
  for (double albedo : {0.99, 0.999, 0.9999}) {
    Medium m;
    m.albedo = albedo;
    VptOptions o;
    o.photons = 100000;
    o.diffusion.enabled = true;
    const VptResult r = run_vpt(SlabShape{kHalfSpace}, m, Beam{}, o);
    const double exact = testing::exact_half_space_reflectance(albedo);
    EXPECT_LT(r.reflectance_stderr, 0.002 * exact) << albedo;  // resolves the bound
    EXPECT_LT(std::fabs(r.reflectance - exact), 0.01 * exact)
        << "alpha " << albedo << ": R = " << r.reflectance << " +- " << r.reflectance_stderr << ", exact "
        << exact;
    EXPECT_LT(r.events_per_photon, 20) << albedo;  // pure VPT: ~100 to ~1000 events per photon
    EXPECT_GT(r.da_per_photon, 0.3) << albedo;
  }
}

// Forward scattering (g = 0.75) biases the isotropic-source DA; the bias falls as the switch distance
// grows (k d_DA, k = 1 and 4), against pure VPT.
TEST(DiffusionSwitch, BiasFallsAsTheSwitchDistanceGrows) {
  Medium m;
  m.albedo = 0.99;
  m.phase = PhaseFunction::henyey_greenstein(0.75);
  VptOptions o;
  o.photons = 50000;
  o.seed = 21;
  const VptResult ref = run_vpt(SlabShape{kHalfSpace}, m, Beam{}, o);
  o.photons = 100000;
  o.diffusion.enabled = true;
  o.diffusion.distance_scale = 1;
  const VptResult near = run_vpt(SlabShape{kHalfSpace}, m, Beam{}, o);
  o.diffusion.distance_scale = 4;
  const VptResult far = run_vpt(SlabShape{kHalfSpace}, m, Beam{}, o);
  const double bias_near = near.reflectance - ref.reflectance, bias_far = far.reflectance - ref.reflectance;
  EXPECT_GT(bias_near, 3 * std::hypot(near.reflectance_stderr, ref.reflectance_stderr));
  EXPECT_GT(bias_near - bias_far, 3 * std::hypot(near.reflectance_stderr, far.reflectance_stderr));
  EXPECT_LT(std::fabs(bias_far), bias_near);
}

}  // namespace
}  // namespace appfab::granular
