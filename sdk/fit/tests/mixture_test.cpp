#include "appfab/fit/mixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "appfab/core/error.h"

namespace appfab::fit {
namespace {

// A target measured by the fitter's own forward model under Σ (tests the optimiser only).
Measurement qd_target(const ForwardModel& model, const PigmentSet& s, const std::vector<double>& c,
                      double d) {
  Measurement m;
  m.sample = "qd-target";
  m.thickness_mm = d;
  std::vector<double> r;
  for (double x = 0.9; x <= 12.0; x += 0.1) r.push_back(x);
  for (const auto& p : predict(model, s, c, d, r)) {
    BandMeasurement b;
    b.centre_nm = p.centre_nm;
    b.rho = p.rho;
    b.r_mm = p.r_mm;
    b.profile = p.profile;
    b.profile_sigma.assign(r.size(), 0.0);
    b.fit_range_mm = std::array<double, 2>{1.0, 10.0};
    m.bands.push_back(b);
  }
  return m;
}

TEST(Mixture, SimilarityIsTheCosineOverPigments) {
  const PigmentSet s = table_a3_pigments();
  const auto a = s.concentration_vector({{"white", 1e-3}, {"red", 1e-5}});
  const auto b = s.concentration_vector({{"white", 2e-3}, {"red", 2e-5}});
  const auto c = s.concentration_vector({{"blue", 1e-4}});
  EXPECT_NEAR(mixture_similarity(s, a, b), 1.0, 1e-12);  // the base is excluded: pure scaling
  EXPECT_NEAR(mixture_similarity(s, a, c), 0.0, 1e-15);
  const auto d = s.concentration_vector({{"white", 1e-3}, {"blue", 1e-3}});
  EXPECT_NEAR(mixture_similarity(s, a, d), 1e-6 / (std::sqrt(1e-6 + 1e-10) * std::sqrt(2e-6)), 1e-12);
  EXPECT_EQ(mixture_similarity(s, a, s.concentration_vector({})), 0.0);
}

TEST(Mixture, LocalWeightsHaveAUnitMaximumPerBand) {
  const PigmentSet s = table_a3_pigments();
  PreparedDatabase db;
  db.components = s.components;
  db.base = s.base;
  db.band_centres_nm = s.band_centres_nm;
  db.c = {s.concentration_vector({{"white", 1e-3}}), s.concentration_vector({{"white", 5e-4}, {"red", 5e-4}}),
          s.concentration_vector({{"blue", 1e-4}})};
  db.z = {{1, 1, 0.5}, {0.5, 1, 1}, {1, 1, 1}};
  const auto w = local_weights(s, db, s.concentration_vector({{"white", 1e-3}}));
  EXPECT_DOUBLE_EQ(w[0][0], 1.0);
  EXPECT_NEAR(w[1][0], 0.5 * std::sqrt(0.5), 1e-12);  // z · cos 45°, then / max (= 1)
  EXPECT_DOUBLE_EQ(w[2][1], 0.0);
  // band 2: raw weights 0.5·1, 1·cos 45°, 0 -> the largest (sample 1) becomes 1
  EXPECT_DOUBLE_EQ(w[1][2], 1.0);
  EXPECT_NEAR(w[0][2], 0.5 / std::sqrt(0.5), 1e-12);
}

TEST(Mixture, LinearGuessAndOptimisationRecoverAForwardModelRecipe) {
  const ForwardModel model;
  const PigmentSet s = table_a3_pigments();
  const auto truth = s.concentration_vector({{"white", 2e-3}, {"yellow", 4e-4}, {"red", 1e-5}});
  const Measurement m = qd_target(model, s, truth, std::numeric_limits<double>::infinity());
  const MaterialFit fit = fit_material(model, m, SingleFitOptions{});
  const auto targets = band_targets(m, fit);
  const MixtureResult lin = linear_mixture(model, s, fit, targets, MixtureOptions{});
  // The single-material fit of a model-made target is exact, so the linear system is consistent.
  EXPECT_NEAR(lin.recipe.at("white"), 2e-3, 2e-5);
  // Start the appearance optimisation away from the truth.
  std::vector<double> start = s.concentration_vector({{"white", 1.5e-3}, {"yellow", 2e-4}, {"red", 2e-5}});
  const MixtureResult opt = optimise_mixture(model, s, targets, start, MixtureOptions{});
  EXPECT_NEAR(opt.recipe.at("white"), 2e-3, 2e-6);
  EXPECT_NEAR(opt.recipe.at("yellow"), 4e-4, 4e-6);
  EXPECT_NEAR(opt.recipe.at("red"), 1e-5, 2e-7);
  EXPECT_LT(opt.total.total, 1e-12);
  EXPECT_LT(opt.total.total, evaluate_mixture(model, s, targets, start).total.total);
  for (const auto& [p, c] : opt.recipe) {
    EXPECT_GE(c, 0.0) << p;
    EXPECT_LE(c, 0.05) << p;
  }
}

TEST(Mixture, BandCountMismatchIsAnError) {
  const ForwardModel model;
  const PigmentSet s = table_a3_pigments();
  std::vector<BandTarget> two(2);
  EXPECT_THROW(evaluate_mixture(model, s, two, s.concentration_vector({})), Error);
}

// Pigments measured at 400/500/600 nm applied to a target at Table A.3's 465/530/630 nm: the
// counts agree, the bands do not. Every mixture entry point refuses it, naming the first band.
TEST(Mixture, BandCentresOfPigmentsAndTargetMustMatch) {
  const ForwardModel model;
  PigmentSet s = table_a3_pigments();
  const Measurement target = qd_target(model, s, s.concentration_vector({{"white", 1e-3}}), 5.0);
  std::vector<BandTarget> targets;
  for (std::size_t b = 0; b < target.bands.size(); ++b)
    targets.push_back(make_band_target(target, b, {1.0, 10.0}, "t"));
  const auto c = s.concentration_vector({{"white", 1e-3}});
  EXPECT_NO_THROW(evaluate_mixture(model, s, targets, c));
  s.band_centres_nm = {400, 500, 600};
  for (const auto& call : std::vector<std::function<void()>>{
           [&] { evaluate_mixture(model, s, targets, c); },
           [&] { optimise_mixture(model, s, targets, c, MixtureOptions{}); }}) {
    try {
      call();
      ADD_FAILURE() << "pigments at 400/500/600 nm were applied to a 465/530/630 nm target";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
      EXPECT_NE(std::string(e.what()).find("band 0: 400 nm in the pigment set but 465 nm in the target"),
                std::string::npos)
          << e.what();
    }
  }
}

// The local method (§3.6) meets a third file: the database. Its bands must be the pigment set's.
TEST(Mixture, LocalRecipeRefusesADatabaseAtOtherBandCentres) {
  const ForwardModel model;
  const PigmentSet s = table_a3_pigments();
  const Measurement target = qd_target(model, s, s.concentration_vector({{"white", 1e-3}}), 5.0);
  std::vector<BandTarget> targets;
  for (std::size_t b = 0; b < target.bands.size(); ++b)
    targets.push_back(make_band_target(target, b, {1.0, 10.0}, "t"));
  PreparedDatabase db;
  db.components = s.components;
  db.base = s.base;
  db.band_centres_nm = {400, 500, 600};
  MixtureResult global;
  global.c = s.concentration_vector({{"white", 1e-3}});
  try {
    local_recipe(model, db, s, targets, global, LocalOptions{});
    ADD_FAILURE() << "a database at 400/500/600 nm was used with pigments at 465/530/630 nm";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("band 0: 465 nm in the pigment set but 400 nm in the database"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace appfab::fit
