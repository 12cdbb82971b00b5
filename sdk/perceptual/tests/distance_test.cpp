// The structure of F̃ (eq. 3.19, 3.20), the extrapolation of the occluded profile and the perceptual
// recipe's optimiser, with a plugged-in colour space (the colour library's is tested in
// colour_space_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "appfab/core/error.h"
#include "appfab/fit/mixture.h"
#include "appfab/optics/qd.h"
#include "appfab/perceptual/distance.h"
#include "appfab/perceptual/recipe.h"

namespace appfab::perceptual {
namespace {

using fit::ForwardModel;
using fit::PigmentSet;

// A plain colour space for the structure tests: Lab-like coordinates linear in the band values
// (lightness through a cube root, as CIELAB's) and the Euclidean difference.
ColourSpace plain_colour() {
  ColourSpace c;
  c.illuminant = "plain";
  c.to_lab = [](const std::vector<double>& v) {
    double mean = 0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    return Lab{100 * std::cbrt(mean), 200 * (v.front() - v[v.size() / 2]),
               200 * (v[v.size() / 2] - v.back())};
  };
  c.delta_e = [](const Lab& a, const Lab& b) {
    return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                     (a[2] - b[2]) * (a[2] - b[2]));
  };
  return c;
}

// A target made by the fitter's own forward model, lit by the §3.4 fibre (a 1 mm disk) and its
// profile occluded below 0.9 mm (§3.4).
Measurement qd_target(const ForwardModel& model, const PigmentSet& s, const std::vector<double>& c,
                      double d) {
  Measurement m;
  m.sample = "qd-target";
  m.thickness_mm = d;
  m.fibre_diameter_mm = 1.0;
  std::vector<double> r;
  for (double x = 0.9; x <= 12.0; x += 0.1) r.push_back(x);
  for (std::size_t b = 0; b < s.num_bands(); ++b) {
    const fit::MixedParameters mp = s.mix(c, b);
    BandMeasurement bm;
    bm.centre_nm = s.band_centres_nm[b];
    bm.rho = model.rho(mp.albedo(), mp.sigma_t_per_mm(), d);
    bm.r_mm = r;
    bm.profile = optics::qd_disk_profile(mp.albedo(), mp.sigma_t_per_mm(), model.eta, d, 0.5, r);
    bm.profile_sigma.assign(r.size(), 0.0);
    bm.fit_range_mm = std::array<double, 2>{1.0, 10.0};
    m.bands.push_back(bm);
  }
  return m;
}

struct Fixture {
  ForwardModel model;
  PigmentSet s = fit::table_a3_pigments();
  std::vector<double> truth = s.concentration_vector({{"white", 2e-3}, {"yellow", 4e-4}, {"red", 1e-5}});
  Measurement m = qd_target(model, s, truth, 30.0);
  fit::MaterialFit tf = fit::fit_material(model, m, fit::SingleFitOptions{});
  ColourSpace colour = plain_colour();
  PerceptualOptions options;
};

TEST(PerceptualOptions, DefaultsAreTheSpecs) {
  const PerceptualOptions o;
  EXPECT_EQ(o.illuminant, "planck:4700");                                // §3.10: the 4700 K halogen
  EXPECT_DOUBLE_EQ(o.translucency_weight / o.reflectance_weight, 25.0);  // §3.10
  EXPECT_NO_THROW(o.validate());
}

TEST(PerceptualOptions, BadValuesNameTheField) {
  auto fails_naming = [](PerceptualOptions o, const std::string& field) {
    try {
      o.validate();
      ADD_FAILURE() << field << ": no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  PerceptualOptions o;
  o.reflectance_weight = -1;
  fails_naming(o, "reflectance_weight = -1");
  o = {};
  o.translucency_weight = -0.5;
  fails_naming(o, "translucency_weight = -0.5");
  o = {};
  o.translucency_weight = std::numeric_limits<double>::quiet_NaN();
  fails_naming(o, "translucency_weight = nan");
  o = {};
  o.translucency_weight = std::numeric_limits<double>::infinity();
  fails_naming(o, "translucency_weight = inf");
  o = {};
  o.reflectance_weight = 0;
  o.translucency_weight = 0;
  fails_naming(o, "both 0");
  o = {};
  o.profile_r0_mm = 3;
  o.profile_r1_mm = 2;
  fails_naming(o, "profile_r1_mm = 2");
  o = {};
  o.samples = 2;
  fails_naming(o, "samples = 2");
  o = {};
  o.illuminant = "";
  fails_naming(o, "illuminant");
}

TEST(PerceptualTarget, ExtrapolatesTheOccludedFirstMillimetre) {
  Fixture f;
  const PerceptualTarget t = prepare_target(f.model, f.m, f.tf, f.colour, f.options);
  ASSERT_EQ(t.r_mm.size(), 48u);
  EXPECT_DOUBLE_EQ(t.r_mm.front(), 0.0);
  EXPECT_DOUBLE_EQ(t.r_mm.back(), 10.0);  // the end of the fit range
  double wsum = 0;
  for (double w : t.weight) wsum += w;
  EXPECT_NEAR(wsum, 1.0, 1e-12);  // trapezoid weights / (r1 − r0)
  // Known truth: the model's own profile of the true mixture, also where nothing was measured.
  for (std::size_t b = 0; b < f.s.num_bands(); ++b) {
    const fit::MixedParameters mp = f.s.mix(f.truth, b);
    const std::vector<double> truth =
        optics::qd_disk_profile(mp.albedo(), mp.sigma_t_per_mm(), f.model.eta, 30.0, 0.5, t.r_mm);
    for (std::size_t i = 0; i < t.r_mm.size(); ++i)
      EXPECT_NEAR(t.profile[b][i] / truth[i], 1.0, 1e-4) << "band " << b << " r " << t.r_mm[i];
  }
  double peak = 0;
  for (const auto& p : t.profile)
    for (double v : p) peak = std::max(peak, v);
  EXPECT_NEAR(t.white_scale_mm2 * peak, 1.0, 1e-12);
}

TEST(PerceptualDistance, IsZeroAtTheTruthAndSumsItsWeightedParts) {
  Fixture f;
  const PerceptualTarget t = prepare_target(f.model, f.m, f.tf, f.colour, f.options);
  const PerceptualDistance at_truth = perceptual_distance(f.model, t, f.colour, f.options, f.s, f.truth);
  EXPECT_LT(at_truth.total, 1e-6);
  const auto other = f.s.concentration_vector({{"white", 1.5e-3}, {"yellow", 6e-4}, {"blue", 2e-5}});
  const PerceptualDistance d = perceptual_distance(f.model, t, f.colour, f.options, f.s, other);
  EXPECT_GT(d.rho_delta_e, 0.1);
  EXPECT_GT(d.translucency, 0.0);
  EXPECT_NEAR(d.total, 1.0 * d.rho_delta_e * d.rho_delta_e + 25.0 * d.translucency, 1e-12 * d.total);
  // The residuals the optimiser sees square-sum to F̃.
  std::vector<double> albedo, sigma_t;
  for (std::size_t b = 0; b < f.s.num_bands(); ++b) {
    albedo.push_back(f.s.mix(other, b).albedo());
    sigma_t.push_back(f.s.mix(other, b).sigma_t_per_mm());
  }
  std::vector<double> res(t.r_mm.size() + 1);
  perceptual_residuals(f.model, t, f.colour, f.options, albedo, sigma_t, res.data());
  double ss = 0;
  for (double x : res) ss += x * x;
  EXPECT_NEAR(ss, d.total, 1e-12 * d.total);
  // Weights act as eq. 3.19 says.
  PerceptualOptions only_rho = f.options;
  only_rho.translucency_weight = 0;
  EXPECT_NEAR(perceptual_distance(f.model, t, f.colour, only_rho, f.s, other).total,
              d.rho_delta_e * d.rho_delta_e, 1e-12);
}

TEST(PerceptualDistance, TheProfileIntegralIsTheTrapezoidRuleOfTheSquaredDifference) {
  // eq. 3.20 by hand on the prepared radii: Ẽ = Σ_i w_i DE(k M̃/M R(r_i), k R̃(r_i))².
  Fixture f;
  f.options.samples = 7;
  f.options.profile_r0_mm = 0.5;
  f.options.profile_r1_mm = 3.5;
  const PerceptualTarget t = prepare_target(f.model, f.m, f.tf, f.colour, f.options);
  ASSERT_EQ(t.r_mm.size(), 7u);
  EXPECT_DOUBLE_EQ(t.r_mm[1], 1.0);
  EXPECT_DOUBLE_EQ(t.weight[0], 1.0 / 12);
  EXPECT_DOUBLE_EQ(t.weight[1], 1.0 / 6);
  const auto other = f.s.concentration_vector({{"white", 3e-3}, {"yellow", 4e-4}});
  std::vector<std::vector<double>> prof(f.s.num_bands());
  double mean = 0;
  for (std::size_t b = 0; b < f.s.num_bands(); ++b) {
    const fit::MixedParameters mp = f.s.mix(other, b);
    prof[b] = optics::qd_disk_profile(mp.albedo(), mp.sigma_t_per_mm(), f.model.eta, 30.0, 0.5, t.r_mm);
    for (std::size_t i = 0; i < t.r_mm.size(); ++i) mean += t.weight[i] * prof[b][i] / 3.0;
  }
  double target_mean = 0;
  for (std::size_t b = 0; b < f.s.num_bands(); ++b)
    for (std::size_t i = 0; i < t.r_mm.size(); ++i) target_mean += t.weight[i] * t.profile[b][i] / 3.0;
  EXPECT_NEAR(t.profile_mean_mm2, target_mean, 1e-15);
  double expected = 0;
  for (std::size_t i = 0; i < t.r_mm.size(); ++i) {
    std::vector<double> v;
    for (std::size_t b = 0; b < f.s.num_bands(); ++b)
      v.push_back(t.white_scale_mm2 * target_mean / mean * prof[b][i]);
    const double de = f.colour.delta_e(f.colour.to_lab(v), t.profile_lab[i]);
    expected += t.weight[i] * de * de;
  }
  EXPECT_NEAR(perceptual_distance(f.model, t, f.colour, f.options, f.s, other).translucency, expected,
              1e-12 * expected);
}

TEST(PerceptualDistance, PartialsMatchFiniteDifferences) {
  Fixture f;
  const PerceptualTarget t = prepare_target(f.model, f.m, f.tf, f.colour, f.options);
  const std::vector<double> albedo{0.99, 0.995, 0.998}, sigma_t{2.5, 1.6, 1.9};
  const std::size_t rows = t.r_mm.size() + 1, nb = 3;
  std::vector<double> res(rows), da(rows * nb), dt(rows * nb);
  perceptual_residuals(f.model, t, f.colour, f.options, albedo, sigma_t, res.data(), da.data(), dt.data());
  for (std::size_t b = 0; b < nb; ++b) {
    for (int which = 0; which < 2; ++which) {
      auto a = albedo, s = sigma_t;
      const double h = which == 0 ? 1e-7 : 1e-6;
      std::vector<double> up(rows), down(rows);
      (which == 0 ? a : s)[b] += h;
      perceptual_residuals(f.model, t, f.colour, f.options, a, s, up.data());
      (which == 0 ? a : s)[b] -= 2 * h;
      perceptual_residuals(f.model, t, f.colour, f.options, a, s, down.data());
      for (std::size_t i = 0; i < rows; ++i) {
        const double fd = (up[i] - down[i]) / (2 * h), an = (which == 0 ? da : dt)[i * nb + b];
        EXPECT_NEAR(an, fd, 1e-4 * std::max(1.0, std::abs(fd)))
            << "band " << b << " row " << i << " " << which;
      }
    }
  }
}

TEST(PerceptualRecipe, ReachesAReproducibleTargetAndNeverEndsAboveItsStart) {
  Fixture f;
  const PerceptualTarget t = prepare_target(f.model, f.m, f.tf, f.colour, f.options);
  const auto bt = fit::band_targets(f.m, f.tf);
  const auto start = f.s.concentration_vector({{"white", 1.5e-3}, {"yellow", 2e-4}, {"red", 2e-5}});
  const PerceptualRecipe r =
      optimise_perceptual(f.model, f.s, t, f.colour, bt, start, fit::MixtureOptions{}, f.options);
  EXPECT_LE(r.distance.total, r.start_distance.total);
  EXPECT_LT(r.distance.total, 1e-3 * r.start_distance.total);
  EXPECT_LT(r.distance.rho_delta_e, 0.05);
  // F̃ sees three coordinates per radius, not the six pigments: the recipe may be a metamer of the
  // truth (§3.10), so only its appearance is checked, not its concentrations.
  for (const auto& [p, c] : r.recipe) {
    EXPECT_GE(c, 0.0) << p;
    EXPECT_LE(c, 0.05) << p;
  }
  EXPECT_NEAR(r.appearance.total, fit::evaluate_mixture(f.model, f.s, bt, r.c).total.total, 1e-15);
}

TEST(PerceptualRecipe, KeepsTheMaxFractionBound) {
  Fixture f;
  const PerceptualTarget t = prepare_target(f.model, f.m, f.tf, f.colour, f.options);
  const auto bt = fit::band_targets(f.m, f.tf);
  fit::MixtureOptions mo;
  mo.max_fraction = 1e-3;  // below the true white fraction
  const auto start = f.s.concentration_vector({{"white", 5e-4}});
  const PerceptualRecipe r = optimise_perceptual(f.model, f.s, t, f.colour, bt, start, mo, f.options);
  for (const auto& [p, c] : r.recipe) EXPECT_LE(c, 1e-3) << p;
  EXPECT_LE(r.distance.total, r.start_distance.total);
}

TEST(PerceptualRecipe, RefusesPigmentsAtOtherBandCentres) {
  Fixture f;
  const PerceptualTarget t = prepare_target(f.model, f.m, f.tf, f.colour, f.options);
  PigmentSet other = f.s;
  other.band_centres_nm[1] += 20;
  EXPECT_THROW(perceptual_distance(f.model, t, f.colour, f.options, other, f.truth), Error);
  EXPECT_THROW(optimise_perceptual(f.model, other, t, f.colour, fit::band_targets(f.m, f.tf), f.truth,
                                   fit::MixtureOptions{}, f.options),
               Error);
  EXPECT_THROW(perceptual_distance(f.model, t, f.colour, f.options, std::vector<double>{0.9, 0.9},
                                   std::vector<double>{1.0, 1.0}),
               Error);
}

}  // namespace
}  // namespace appfab::perceptual
