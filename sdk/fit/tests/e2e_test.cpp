// End to end on Monte Carlo measurements with known ground truth (no inverse crime): a one-band
// white/red/base pigment set (Table A.3's 530 nm values), the §3.5.1 database layout, global
// pigments, a global and a local recipe for an unseen target, checked against the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "appfab/core/progress.h"
#include "appfab/fit/mixture.h"
#include "appfab/fit/synthetic.h"

namespace appfab::fit {
namespace {

PigmentSet one_band_set() {
  PigmentSet s;
  s.components = {"white", "red", "base"};
  s.band_centres_nm = {530};
  s.sigma_s_per_mm = {{900}, {0.01}, {2e-6}};  // Table A.3, green band
  s.sigma_a_per_mm = {{0.002}, {1100}, {0.001}};
  return s;
}

SynthOptions fast_synth() {
  SynthOptions o;
  o.photons = 10000;
  o.seed = 11;
  o.r_max_mm = 10;
  o.bin_mm = 0.2;
  return o;
}

TEST(EndToEnd, RecipeForAnUnseenMonteCarloTargetMatchesTheTruth) {
  Progress::set_global_enabled(false);
  const PigmentSet truth = one_band_set();
  // Semi-infinite samples: the slab images of the QD model cost ~10x (speed of the test only).
  const double d = std::numeric_limits<double>::infinity();
  const Database db = synthesize_database(truth, design_database(truth), d, fast_synth());
  ASSERT_EQ(db.samples.size(), 9u);
  // Eq. 3.7 as printed (w_ρ = 1): at 10k photons the MC ρ̄ carries ~0.5 % noise, and a heavier ρ
  // weight (the default, 100) trades concentration accuracy for matching that noise (white 18 % off
  // at w_ρ = 100). This test checks recovery of the concentrations, the pipeline's other end.
  ForwardModel model;
  model.rho_weight = 1.0;
  const PreparedDatabase prepared = prepare_database(model, db, SingleFitOptions{});
  PigmentFitSummary summary;
  const PigmentSet est = fit_global_pigments(model, prepared, PigmentFitOptions{}, &summary);
  // White's scattering and red's absorption dominate the appearance: they are recovered.
  EXPECT_NEAR(est.sigma_s_per_mm[0][0], 900, 0.15 * 900);
  EXPECT_NEAR(est.sigma_a_per_mm[1][0], 1100, 0.25 * 1100);
  for (const auto& row : summary.residuals) EXPECT_LT(row[0].total, 0.01);

  SynthOptions to = fast_synth();
  to.seed = 99;
  const std::map<std::string, double> truth_c = {{"white", 0.0022}, {"red", 2.2e-5}};
  const Measurement target = synthesize(truth, truth.concentration_vector(truth_c), d, "t", to);
  const MaterialFit tf = fit_material(model, target, SingleFitOptions{});
  const auto bt = band_targets(target, tf);
  const MixtureResult lin = linear_mixture(model, est, tf, bt, MixtureOptions{});
  const MixtureResult global = optimise_mixture(model, est, bt, lin.c, MixtureOptions{});
  EXPECT_NEAR(global.recipe.at("white"), 0.0022, 0.15 * 0.0022);
  EXPECT_NEAR(global.recipe.at("red"), 2.2e-5, 0.2 * 2.2e-5);
  EXPECT_LE(global.total.total, lin.total.total);  // the appearance optimisation improves on the guess
  LocalOptions lo;
  lo.max_iterations = 1;
  const LocalResult local = local_recipe(model, prepared, est, bt, global, lo);
  EXPECT_GE(local.rounds, 1);
  EXPECT_NEAR(local.mixture.recipe.at("white"), 0.0022, 0.15 * 0.0022);
  EXPECT_NEAR(local.mixture.recipe.at("red"), 2.2e-5, 0.2 * 2.2e-5);

  // The samples (and bands) run on threads; the results do not depend on how many.
  PigmentFitOptions serial;
  serial.threads = 1;
  SingleFitOptions serial_single;
  serial_single.threads = 1;
  const PreparedDatabase prepared1 = prepare_database(model, db, serial_single);
  const PigmentSet est1 = fit_global_pigments(model, prepared1, serial);
  for (std::size_t p = 0; p < est.components.size(); ++p) {
    EXPECT_EQ(est1.sigma_s_per_mm[p][0], est.sigma_s_per_mm[p][0]) << est.components[p];
    EXPECT_EQ(est1.sigma_a_per_mm[p][0], est.sigma_a_per_mm[p][0]) << est.components[p];
  }
  MixtureOptions serial_mix;
  serial_mix.threads = 1;
  const MixtureResult global1 = optimise_mixture(model, est, bt, lin.c, serial_mix);
  EXPECT_EQ(global1.c, global.c);
}

}  // namespace
}  // namespace appfab::fit
