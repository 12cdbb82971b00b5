#include "appfab/optics/rte_slab.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "appfab/core/error.h"
#include "appfab/optics/mc.h"

namespace appfab::optics {
namespace {

constexpr double kSemiInfinite = std::numeric_limits<double>::infinity();

TEST(RteSlab, ReproducesVanDeHulstMatchedSlab) {
  // n = 1, a = 0.9, g = 0.75, tau = 2: R_d = 0.09739, T_t = 0.66096 (van de Hulst 1980, via Prahl 1995).
  RteMedium m;
  m.albedo = 0.9;
  m.g = 0.75;
  m.eta = 1.0;
  m.quadrature_points = 64;
  const RteResult r = RteSolver(m).solve(2.0);
  EXPECT_NEAR(r.diffuse_reflectance, 0.09739, 2e-5);
  EXPECT_NEAR(r.diffuse_transmittance + r.unscattered_transmittance, 0.66096, 2e-5);
  EXPECT_NEAR(r.unscattered_transmittance, std::exp(-2.0), 1e-15);
}

TEST(RteSlab, ReproducesAddingDoublingSemiInfiniteWithFresnel) {
  // Note quantized-diffusion.md §4.3: n = 1.4, mu_a = 0.01, mu_s = 10 /mm, g = 0.9, semi-infinite:
  // adding-doubling diffuse reflectance per incident photon UR1 - R_sp = 0.60399.
  RteMedium m;
  m.albedo = 10 / 10.01;
  m.g = 0.9;
  m.eta = 1.4;
  m.quadrature_points = 64;
  const double r_sp = std::pow(0.4 / 2.4, 2);
  const RteResult r = RteSolver(m).solve(kSemiInfinite);
  EXPECT_NEAR(r.diffuse_reflectance * (1 - r_sp), 0.60399, 3e-4);
}

TEST(RteSlab, ConvergesInQuadratureAndThickness) {
  for (double a : {0.5, 0.99, 0.99999}) {
    RteMedium m;
    m.albedo = a;
    m.eta = 1.41;
    m.quadrature_points = 24;
    const RteSolver s24(m);
    m.quadrature_points = 48;
    const RteSolver s48(m);
    for (double tau : {0.01, 1.0, 30.0, kSemiInfinite}) {
      const double r24 = s24.solve(tau).diffuse_reflectance, r48 = s48.solve(tau).diffuse_reflectance;
      EXPECT_NEAR(r24 / r48 - 1, 0, 2e-6) << "a = " << a << " tau = " << tau;
    }
    // A thick enough slab equals the semi-infinite medium.
    const double thick = 40 / std::sqrt(3 * (1 - a));
    EXPECT_NEAR(s24.solve(thick).diffuse_reflectance / s24.solve(kSemiInfinite).diffuse_reflectance - 1, 0,
                1e-9);
  }
}

TEST(RteSlab, ConservesEnergyWithoutAbsorptionLimit) {
  // a -> 1 in a finite slab: R + T -> 1 (nothing absorbed); check at a = 1 - 1e-9.
  RteMedium m;
  m.albedo = 1 - 1e-9;
  m.eta = 1.41;
  const RteResult r = RteSolver(m).solve(3.0);
  const double total = r.diffuse_reflectance + r.diffuse_transmittance + r.unscattered_reflectance +
                       r.unscattered_transmittance;
  EXPECT_NEAR(total, 1.0, 1e-6);
  m.albedo = 0;
  const RteResult z = RteSolver(m).solve(1.0);
  EXPECT_EQ(z.diffuse_reflectance, 0.0);
}

TEST(RteSlab, AgreesWithMonteCarloOnMismatchedSlabs) {
  // Independent check of both engines: the same medium, kInside source, n = 1.5 in air, g = 0.
  for (double tau : {1.0, kSemiInfinite}) {
    RteMedium m;
    m.albedo = 0.9;
    m.eta = 1.5;
    const RteResult rte = RteSolver(m).solve(tau);
    McSlab slab{{McLayer{0.9, 1.0, 0.0, 1.5, tau}}, 1.0, 1.0};
    McOptions opt;
    opt.photons = 100000;
    opt.seed = 11;
    const McResult mc = run_mc(slab, McSource{McSource::kInside}, opt);
    EXPECT_NEAR(mc.diffuse_reflectance - mc.unscattered_reflectance, rte.diffuse_reflectance,
                3 * mc.diffuse_reflectance_stderr)
        << "tau = " << tau;
    if (std::isfinite(tau)) {
      EXPECT_NEAR(mc.transmittance - mc.unscattered_transmittance, rte.diffuse_transmittance,
                  3 * mc.transmittance_stderr);
      EXPECT_NEAR(mc.unscattered_reflectance, rte.unscattered_reflectance, 0.002);
    }
  }
}

TEST(RteSlab, RejectsBadInput) {
  RteMedium m;
  m.albedo = 1.0;
  EXPECT_THROW(RteSolver{m}, Error);
  m.albedo = 0.5;
  m.mu0 = 0;
  EXPECT_THROW(RteSolver{m}, Error);
  m.mu0 = 1;
  EXPECT_THROW(RteSolver(m).solve(-1.0), Error);
  EXPECT_THROW(RteSolver(m).solve(std::nan("")), Error);
}

}  // namespace
}  // namespace appfab::optics
