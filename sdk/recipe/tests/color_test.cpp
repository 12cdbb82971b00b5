// The colour of a recipe, P_Lab(c, d) of spec §3.7.1.
#include "appfab/recipe/color.h"

#include <gtest/gtest.h>

#include "appfab/color/band_responses.h"
#include "appfab/color/cie.h"
#include "appfab/color/difference.h"
#include "appfab/color/reflectance_sets.h"
#include "appfab/core/error.h"
#include "appfab/optics/rho_table.h"

#include <cmath>

namespace appfab::recipe {
namespace {

TEST(RecipeColor, EqualsReconstructionThenColorimetryStepByStep) {
  const fit::PigmentSet s = fit::table_a3_pigments();
  const fit::ForwardModel model;
  const RecipeColorModel m = RecipeColorModel::with_defaults(s, model, "D65");
  const std::vector<double> c = s.concentration_vector({{"white", 0.01}, {"red", 0.002}, {"yellow", 0.003}});
  const double d_mm = 30.0;
  // By hand: ρ per band from the mix, spectrum, XYZ under D65, Lab.
  std::vector<double> rho(s.num_bands());
  for (std::size_t b = 0; b < rho.size(); ++b) {
    const fit::MixedParameters p = s.mix(c, b);
    rho[b] = model.rho(p.albedo(), p.sigma_t_per_mm(), d_mm);
  }
  EXPECT_EQ(m.rho(c, d_mm), rho);
  const color::Reconstructor rec =
      color::default_reconstructor(color::gaussian_band_responses(s.band_centres_nm));
  // ρ (inside to inside) to the diffuse reflectance seen from air: F_t(0) (1 − 2C1(1/η)).
  const double F0 = std::pow((1.41 - 1.0) / (1.41 + 1.0), 2);  // normal-incidence Fresnel
  const double s_rho = (1.0 - F0) * optics::rho_exit_normalization(1.41);
  EXPECT_NEAR(m.reflectance_per_rho(), s_rho, 1e-12);
  EXPECT_NEAR(s_rho, 0.971057 * 0.92166, 1e-5);
  const Eigen::VectorXd spectrum = rec.reconstruct(s_rho * Eigen::Map<const Eigen::VectorXd>(rho.data(), 3));
  const color::TristimulusWeights w =
      color::tristimulus_weights(color::illuminant("D65"), rec.wavelengths_nm());
  const color::Lab expected = w.lab(std::vector<double>(spectrum.data(), spectrum.data() + spectrum.size()));
  const color::Lab got = m.lab(c, d_mm);
  EXPECT_NEAR(got.L, expected.L, 1e-9);
  EXPECT_NEAR(got.a, expected.a, 1e-9);
  EXPECT_NEAR(got.b, expected.b, 1e-9);
  EXPECT_LT((m.spectrum(c, d_mm) - spectrum).cwiseAbs().maxCoeff(), 1e-12);
  // A red-yellow mix looks red-yellow: a* > 0, b* > 0.
  EXPECT_GT(got.a, 0.0);
  EXPECT_GT(got.b, 0.0);
}

TEST(RecipeColor, ASpectrumInTheBasisSpanComesBackWithItsOwnColour) {
  // Known truth: a reflectance r = m + B k in the span of the 3-vector basis; its band values
  // H r give back exactly r, so the colour of those band values is the colour of r.
  const fit::PigmentSet s = fit::table_a3_pigments();
  const RecipeColorModel m = RecipeColorModel::with_defaults(s, fit::ForwardModel{}, "planck:4700");
  const color::Reconstructor& rec = m.reconstructor();
  const Eigen::VectorXd r = rec.mean() + 0.3 * rec.basis().col(0) - 0.1 * rec.basis().col(2);
  const Eigen::VectorXd bands = rec.responses().apply(r) / m.reflectance_per_rho();  // as ρ
  const color::Lab got = m.lab_from_rho(std::vector<double>(bands.data(), bands.data() + bands.size()));
  const color::Lab truth = color::xyz_to_lab(
      color::reflectance_xyz(
          color::Spectrum{rec.wavelengths_nm(), std::vector<double>(r.data(), r.data() + r.size())},
          color::illuminant("planck:4700")),
      m.white());
  EXPECT_LT(color::ciede2000(got, truth), 1e-9);
}

TEST(RecipeColor, RecipeFileAndConcentrationVectorAgree) {
  const fit::PigmentSet s = fit::table_a3_pigments();
  const RecipeColorModel m = RecipeColorModel::with_defaults(s, fit::ForwardModel{}, "A");
  Recipe r;
  r.concentrations = {{"blue", 0.001}, {"white", 0.02}};
  r.thickness_mm = 10.0;
  const color::Lab a = m.lab(r), b = m.lab(s.concentration_vector(r.concentrations), 10.0);
  EXPECT_EQ(a.L, b.L);
  EXPECT_EQ(a.b, b.b);
  // More black pigment, darker replica.
  const color::Lab dark =
      m.lab(s.concentration_vector({{"blue", 0.001}, {"white", 0.02}, {"black", 0.01}}), 10.0);
  EXPECT_LT(dark.L, a.L);
  // A white semi-infinite slab (ρ = 1.085) is a near-perfect white to a viewer: L* just below 100.
  const color::Lab white =
      m.lab(s.concentration_vector({{"white", 0.05}}), std::numeric_limits<double>::infinity());
  EXPECT_GT(white.L, 97.0);
  EXPECT_LT(white.L, 100.0);
}

TEST(RecipeColor, BandsOfTheReconstructorMustBeThePigments) {
  const fit::PigmentSet s = fit::table_a3_pigments();
  const color::Reconstructor five =
      color::default_reconstructor(color::gaussian_band_responses({450, 500, 550, 600, 650}));
  EXPECT_THROW(RecipeColorModel(s, fit::ForwardModel{}, five, color::illuminant("D65")), Error);
  const RecipeColorModel m = RecipeColorModel::with_defaults(s, fit::ForwardModel{});
  EXPECT_THROW(m.lab_from_rho({0.5, 0.5}), Error);
  EXPECT_THROW(RecipeColorModel::with_defaults(s, fit::ForwardModel{}, "F2"), Error);
}

}  // namespace
}  // namespace appfab::recipe
