// F̃ in the colour library's CIELAB (§3.7.1) and the perceptual recipe against the §3.5.4 recipe on
// Monte Carlo targets with known truth (spec §3.10).
#include <gtest/gtest.h>

#include <cmath>

#include "appfab/color/cie.h"
#include "appfab/color/difference.h"
#include "appfab/core/error.h"
#include "appfab/core/progress.h"
#include "appfab/fit/mixture.h"
#include "appfab/fit/synthetic.h"
#include "appfab/perceptual/colour_space.h"
#include "appfab/perceptual/recipe.h"
#include "appfab/recipe/color.h"

namespace appfab::perceptual {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ColourSpace, UnknownIlluminantsAndBadTemperaturesAreNamed) {
  EXPECT_NO_THROW(check_illuminant("D65"));
  EXPECT_NO_THROW(check_illuminant("A"));
  EXPECT_NO_THROW(check_illuminant("planck:4700"));
  EXPECT_NE(error_of([] { check_illuminant("D50x"); }).find("D50x"), std::string::npos);
  EXPECT_NE(
      error_of([] { check_illuminant("planck:-5"); }).find("illuminant 'planck:-5': temperature_k = -5"),
      std::string::npos);
  EXPECT_NE(error_of([] { check_illuminant("planck:0"); }).find("must be > 0"), std::string::npos);
  EXPECT_NE(error_of([] { colour_space("halogen", {465, 530, 630}); }).find("halogen"), std::string::npos);
}

TEST(ColourSpace, IsTheColourLibrarysLabAndCiede2000) {
  const std::vector<double> centres{465, 530, 630};
  const ColourSpace d65 = colour_space("D65", centres);
  // A flat band vector is (nearly) a grey: a* and b* small, L* of its Y (Munsell-trained basis), the
  // reflectance seen from air being F_t(0) (1 − 2C1(1/η)) ρ.
  const Lab grey = d65.to_lab({0.5, 0.5, 0.5});
  const double seen = recipe::RecipeColorModel::reflectance_per_rho(1.41) * 0.5;
  EXPECT_NEAR(grey[0], 116 * std::cbrt(seen) - 16, 1.5);
  EXPECT_LT(std::hypot(grey[1], grey[2]), 5.0);
  // Affine in the band values (reconstruction and the XYZ sum are linear): brighter red band, redder.
  const Lab reddish = d65.to_lab({0.3, 0.3, 0.7});
  EXPECT_GT(reddish[1], grey[1] + 10);
  // delta_e is CIEDE2000 (Sharma et al. 2005, Table 1 pair 1: 2.0425).
  EXPECT_NEAR(d65.delta_e({50.0, 2.6772, -79.7751}, {50.0, 0.0, -82.7485}), 2.0425, 1e-4);
  // The same reflectances look different under another illuminant.
  const ColourSpace a = colour_space("A", centres);
  EXPECT_GT(std::abs(a.to_lab({0.3, 0.3, 0.7})[1] - reddish[1]), 0.5);
  // The colour of a ρ vector is the colour library's colour of a recipe's ρ (recipe/color.h).
  const fit::PigmentSet s = fit::table_a3_pigments();
  const fit::ForwardModel model;
  const auto p_lab = recipe::RecipeColorModel::with_defaults(s, model, "D65").lab_from_rho({0.3, 0.3, 0.7});
  EXPECT_NEAR(reddish[0], p_lab.L, 1e-9);
  EXPECT_NEAR(reddish[1], p_lab.a, 1e-9);
  EXPECT_NEAR(reddish[2], p_lab.b, 1e-9);
  const auto rgb = d65.to_srgb({0.5, 0.5, 0.5});
  for (double x : rgb) EXPECT_NEAR(x, rgb[0], 0.05);
  EXPECT_EQ(report_illuminants("planck:4700"), (std::vector<std::string>{"D65", "A", "planck:4700"}));
  EXPECT_EQ(report_illuminants("A"), (std::vector<std::string>{"D65", "A"}));
}

// Monte Carlo targets of Table A.3 mixtures (known truth) and the true pigments: the perceptual
// recipe is never further from the target in F̃ than the §3.5.4 recipe, and closer on most.
TEST(PerceptualRecipe, IsNotAboveTheSection354RecipeOnSyntheticTargets) {
  Progress::set_global_enabled(false);
  const fit::PigmentSet s = fit::table_a3_pigments();
  const fit::ForwardModel model;
  const ColourSpace colour = colour_space("planck:4700", s.band_centres_nm);
  const PerceptualOptions o;
  fit::SynthOptions so;
  so.photons = 20000;
  so.threads = 1;
  const auto design = fit::design_targets(s, 3, 23);
  int closer = 0;
  for (std::size_t t = 0; t < design.size(); ++t) {
    so.seed = 100 + t;
    const Measurement m =
        fit::synthesize(s, s.concentration_vector(design[t].concentrations), 30.0, design[t].name, so);
    const fit::MaterialFit tf = fit::fit_material(model, m, fit::SingleFitOptions{});
    const auto bt = fit::band_targets(m, tf);
    const fit::MixtureResult lin = fit::linear_mixture(model, s, tf, bt, fit::MixtureOptions{});
    const fit::MixtureResult global = fit::optimise_mixture(model, s, bt, lin.c, fit::MixtureOptions{});
    const PerceptualTarget pt = prepare_target(model, m, tf, colour, o);
    const PerceptualRecipe pr =
        optimise_perceptual(model, s, pt, colour, bt, global.c, fit::MixtureOptions{}, o);
    const double f_global = perceptual_distance(model, pt, colour, o, s, global.c).total;
    EXPECT_LE(pr.distance.total, f_global) << design[t].name;
    EXPECT_DOUBLE_EQ(pr.start_distance.total, f_global) << design[t].name;
    closer += pr.distance.total < f_global;
    // ΔE00 of ρ of the perceptual recipe: the same as perceptual_distance's, by rho_delta_e00.
    EXPECT_NEAR(rho_delta_e00(model, s, pr.c, m, colour), pr.distance.rho_delta_e, 1e-9) << design[t].name;
  }
  EXPECT_GE(closer, 2);
}

}  // namespace
}  // namespace appfab::perceptual
