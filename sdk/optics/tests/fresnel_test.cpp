#include "appfab/optics/fresnel.h"

#include <gtest/gtest.h>

#include <cmath>

#include "appfab/core/error.h"

namespace appfab::optics {
namespace {

TEST(Fresnel, NormalIncidenceMatchesClosedForm) {
  for (double n : {1.0, 1.33, 1.41, 1.5, 2.4}) {
    const double expected = std::pow((n - 1) / (n + 1), 2);
    EXPECT_NEAR(fresnel_reflectance(1.0, n, 1.0), expected, 1e-15);
    EXPECT_NEAR(fresnel_reflectance(n, 1.0, 1.0), expected, 1e-15);
    EXPECT_NEAR(fresnel_transmittance(1.0, n, 1.0), 1 - expected, 1e-15);
  }
}

TEST(Fresnel, KnownObliqueValueAndGrazing) {
  // Air -> glass n = 1.5 at 45 deg: Rs = 0.0920, Rp = 0.00846 (Hecht, Optics, Fig. 4.49) -> mean 0.0502.
  const double c45 = std::cos(M_PI / 4);
  const double ct = std::sqrt(1 - 0.5 / 2.25);
  const double rs = (c45 - 1.5 * ct) / (c45 + 1.5 * ct), rp = (1.5 * c45 - ct) / (1.5 * c45 + ct);
  EXPECT_NEAR(fresnel_reflectance(1.0, 1.5, c45), 0.5 * (rs * rs + rp * rp), 1e-15);
  EXPECT_NEAR(fresnel_reflectance(1.0, 1.5, c45), 0.0502, 2e-4);
  EXPECT_DOUBLE_EQ(fresnel_reflectance(1.0, 1.5, 0.0), 1.0);  // grazing
}

TEST(Fresnel, TotalInternalReflectionAndReciprocity) {
  const double n = 1.41;
  const double mu_c = std::sqrt(1 - 1 / (n * n));
  EXPECT_EQ(fresnel_reflectance(n, 1.0, mu_c * 0.999), 1.0);
  EXPECT_LT(fresnel_reflectance(n, 1.0, mu_c * 1.01), 1.0);
  EXPECT_EQ(refracted_cos(n, 1.0, 0.5), 0.0);
  // Stokes reciprocity: R(1 -> n, theta_i) = R(n -> 1, theta_t).
  for (double ci : {0.2, 0.5, 0.9}) {
    const double ct = refracted_cos(1.0, n, ci);
    EXPECT_NEAR(fresnel_reflectance(1.0, n, ci), fresnel_reflectance(n, 1.0, ct), 1e-14);
    EXPECT_NEAR(refracted_cos(n, 1.0, ct), ci, 1e-14);
  }
}

TEST(Fresnel, MomentsMatchPublishedValues) {
  // Exact moments by quadrature (d'Eon & Irving 2011, quantized diffusion; docs/optics.md):
  // eta = 1.4 -> 2C1 = 0.52899, 3C2 = 0.38878, A = 2.9485.
  EXPECT_NEAR(fresnel_moment_2c1(1.4), 0.52899, 1e-5);
  EXPECT_NEAR(fresnel_moment_3c2(1.4), 0.38878, 1e-5);
  EXPECT_NEAR(boundary_a(1.4), 2.9485, 1e-4);
  // Index matched: no reflection at all.
  EXPECT_NEAR(fresnel_moment_2c1(1.0), 0.0, 1e-15);
  EXPECT_NEAR(boundary_a(1.0), 1.0, 1e-15);
  // Egan-Hilgeman fit of the internal diffuse reflectance (Groenhuis 1983), good to ~0.3 %:
  // F_dr = -1.440/n^2 + 0.710/n + 0.668 + 0.0636 n.
  for (double n : {1.3, 1.41, 1.5}) {
    const double fdr = -1.440 / (n * n) + 0.710 / n + 0.668 + 0.0636 * n;
    EXPECT_NEAR(fresnel_moment_2c1(n), fdr, 0.004) << n;
  }
  // The d'Eon-Irving polynomial fit (Habel et al. 2013 eq. 8) is within 1e-3 of the quadrature.
  const double e = 1.41;
  const double fit = -9.23372 + 22.2272 * e - 20.9292 * e * e + 10.2291 * e * e * e -
                     2.54396 * std::pow(e, 4) + 0.254913 * std::pow(e, 5);
  EXPECT_NEAR(fresnel_moment_2c1(e), fit, 1.5e-3);
  // Reciprocity of hemispherical transmittance: eta^2 (1 - 2C1(eta)) = 1 - 2C1(1/eta).
  EXPECT_NEAR(e * e * (1 - fresnel_moment_2c1(e)), 1 - fresnel_moment_2c1(1 / e), 1e-12);
}

TEST(Fresnel, RejectsBadArguments) {
  EXPECT_THROW(fresnel_reflectance(0.0, 1.0, 0.5), Error);
  EXPECT_THROW(fresnel_reflectance(1.0, -1.0, 0.5), Error);
  EXPECT_THROW(fresnel_reflectance(1.0, 1.5, 1.5), Error);
  EXPECT_THROW(fresnel_reflectance(1.0, 1.5, -0.1), Error);
  EXPECT_THROW(fresnel_moment_2c1(std::nan("")), Error);
  try {
    fresnel_reflectance(1.0, 1.5, 2.0);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cos_theta_i"), std::string::npos);
  }
}

}  // namespace
}  // namespace appfab::optics
