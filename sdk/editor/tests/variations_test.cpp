// Colour (§3.7.2) and translucency (§3.7.3) variations, and the gamut, on the spec's Table A.3 pigments.
#include <gtest/gtest.h>

#include <cmath>

#include "appfab/color/difference.h"
#include "appfab/core/error.h"
#include "appfab/editor/colour_variations.h"
#include "appfab/editor/gamut.h"
#include "appfab/editor/translucency.h"
#include "test_recipes.h"

namespace appfab::editor {
namespace {

using testing::six_pigment_recipe;

struct Fixture {
  fit::PigmentSet set = fit::table_a3_pigments();
  fit::ForwardModel model;
  recipe::RecipeColorModel colour = recipe::RecipeColorModel::with_defaults(set, model, "D65");
  recipe::Recipe r = six_pigment_recipe();
  std::vector<double> x = fractions_of(set, r);
  color::Lab lab_at(const std::vector<double>& xx) const {
    return colour.lab(full_concentrations(set, xx), r.thickness_mm);
  }
  std::vector<double> moved(const Eigen::VectorXd& d) const {
    std::vector<double> out = x;
    for (std::size_t i = 0; i < out.size(); ++i) out[i] += d[static_cast<Eigen::Index>(i)];
    return out;
  }
};

TEST(ColourJacobian, MatchesTheModelAndItsPseudoInverse) {
  Fixture f;
  const ColourJacobian j = colour_jacobian(f.colour, f.x, f.r.thickness_mm);
  ASSERT_EQ(j.j.cols(), 6);
  EXPECT_EQ(j.rank, 3);
  EXPECT_EQ(j.step, kFiniteDifferenceStep);
  // J V_Lab = I (3 × 3): the pseudo-inverse of a full-rank 3 × 6 matrix is a right inverse.
  EXPECT_LT((j.j * j.v_lab - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  // V's trailing columns are the null space: J V_t = 0.
  EXPECT_LT((j.j * j.v.rightCols(3)).norm(), 1e-9 * j.singular_values[0]);
  // More black darkens (∂L*/∂x_black < 0), more white lightens.
  const auto names = pigment_names(f.set);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == "black") {
      EXPECT_LT(j.j(0, static_cast<Eigen::Index>(i)), 0.0);
    }
    if (names[i] == "white") {
      EXPECT_GT(j.j(0, static_cast<Eigen::Index>(i)), 0.0);
    }
  }
}

// The colour step: Lab(x + V_Lab ΔLab) = Lab(x) + ΔLab to first order. Tolerance: for a 1-unit step
// along each axis the achieved colour is within 10 % of the step (ΔE00 and ΔE*ab between the achieved
// and the requested Lab ≤ 0.1), and the error shrinks as the step squared (second order) — halving
// the step divides it by about 4 (between 3 and 5).
TEST(ColourVariations, AStepMovesLabByTheRequestedAmountToFirstOrder) {
  Fixture f;
  const ColourJacobian j = colour_jacobian(f.colour, f.x, f.r.thickness_mm);
  const color::Lab lab0 = f.lab_at(f.x);
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {+1.0, -1.0}) {
      double err[2] = {0, 0};
      for (int k = 0; k < 2; ++k) {
        const double step = k == 0 ? 1.0 : 0.5;
        color::Lab d{0, 0, 0};
        (axis == 0 ? d.L : axis == 1 ? d.a : d.b) = sign * step;
        const color::Lab got = f.lab_at(f.moved(colour_step(j, d)));
        const color::Lab want{lab0.L + d.L, lab0.a + d.a, lab0.b + d.b};
        err[k] = color::delta_e_ab(got, want);
        if (k == 0) {
          EXPECT_LE(err[k], 0.1 * step) << "axis " << axis << " sign " << sign;
          EXPECT_LE(color::ciede2000(got, want), 0.1 * step) << "axis " << axis << " sign " << sign;
        }
      }
      if (err[0] > 1e-6) {  // above the finite-difference floor: second order
        EXPECT_GT(err[0] / err[1], 3.0) << "axis " << axis;
        EXPECT_LT(err[0] / err[1], 5.0) << "axis " << axis;
      }
    }
}

TEST(Translucency, TScalesMeanSigmaTAndKeepsTheColour) {
  Fixture f;
  const ColourJacobian j = colour_jacobian(f.colour, f.x, f.r.thickness_mm);
  const TranslucencyBasis b = translucency_basis(j, f.set, f.x);
  ASSERT_TRUE(b.t && b.s && b.r) << b.t_reason << b.s_reason << b.r_reason;
  EXPECT_EQ(b.null_dimension, 3);
  // Orthonormal, colour-neutral (J v = 0), and S, R keep ⟨σ_t⟩ (g·v = 0).
  const Eigen::VectorXd& t = *b.t;
  const Eigen::VectorXd& s = *b.s;
  const Eigen::VectorXd& r = *b.r;
  EXPECT_NEAR(t.norm(), 1.0, 1e-12);
  EXPECT_NEAR(s.norm(), 1.0, 1e-12);
  EXPECT_NEAR(r.norm(), 1.0, 1e-12);
  EXPECT_NEAR(t.dot(s), 0.0, 1e-12);
  EXPECT_NEAR(t.dot(r), 0.0, 1e-12);
  EXPECT_NEAR(s.dot(r), 0.0, 1e-12);
  for (const Eigen::VectorXd* v : {&t, &s, &r}) EXPECT_LT((j.j * *v).norm(), 1e-9 * j.singular_values[0]);
  EXPECT_NEAR(b.gradient.dot(s), 0.0, 1e-9 * b.gradient.norm());
  EXPECT_NEAR(b.gradient.dot(r), 0.0, 1e-9 * b.gradient.norm());
  // T is the direction closest to C = x in V_t's span orthogonal to S, R: T·x > 0.
  EXPECT_GT(t.dot(Eigen::Map<const Eigen::VectorXd>(f.x.data(), 6)), 0.0);
  // A step along T that scales ⟨σ_t⟩ by s = 1.2 does so (⟨σ_t⟩ is affine in x) ...
  const double t0 = mean_sigma_t_per_mm(f.set, full_concentrations(f.set, f.x));
  const double alpha = (1.2 - 1.0) * t0 / b.gradient.dot(t);
  const std::vector<double> xt = f.moved(t * alpha);
  EXPECT_NEAR(mean_sigma_t_per_mm(f.set, full_concentrations(f.set, xt)), 1.2 * t0, 1e-9 * t0);
  // ... and keeps the Lab of ρ within 0.5 ΔE00 (second-order change along a null direction; this
  // 10 mm slab measured 0.2x, see docs/editor.md).
  EXPECT_LT(color::ciede2000(f.lab_at(xt), f.lab_at(f.x)), 0.5);
}

// S and R leave colour and ⟨σ_t⟩ unchanged to first order: ⟨σ_t⟩ exactly (g·S = 0), and the colour
// change of a step of length ℓ = 0.2 |x| (the editor's default for s = 1.2) stays under 0.01 ΔE00
// (measured 2.4e-6 ΔE*ab on this recipe: what is left is the finite-difference error of J, linear in
// ℓ). Where the change is above 1e-3 it must shrink as ℓ² (ratio 3–5 for ℓ vs ℓ/2).
TEST(Translucency, SAndRKeepColourAndMeanSigmaTToFirstOrder) {
  Fixture f;
  const ColourJacobian j = colour_jacobian(f.colour, f.x, f.r.thickness_mm);
  const TranslucencyBasis b = translucency_basis(j, f.set, f.x);
  ASSERT_TRUE(b.s && b.r);
  const double len = 0.2 * Eigen::Map<const Eigen::VectorXd>(f.x.data(), 6).norm();
  const double t0 = mean_sigma_t_per_mm(f.set, full_concentrations(f.set, f.x));
  const color::Lab lab0 = f.lab_at(f.x);
  for (const Eigen::VectorXd* v : {&*b.s, &*b.r})
    for (double sign : {+1.0, -1.0}) {
      const std::vector<double> x1 = f.moved(*v * (sign * len)), x2 = f.moved(*v * (sign * len / 2));
      EXPECT_NEAR(mean_sigma_t_per_mm(f.set, full_concentrations(f.set, x1)), t0, 1e-9 * t0);
      const double e1 = color::delta_e_ab(f.lab_at(x1), lab0), e2 = color::delta_e_ab(f.lab_at(x2), lab0);
      EXPECT_LT(color::ciede2000(f.lab_at(x1), lab0), 0.01);
      if (e1 > 1e-3) {
        EXPECT_GT(e1 / e2, 3.0);
        EXPECT_LT(e1 / e2, 5.0);
      }
    }
}

TEST(Translucency, TooFewPigmentsAreReportedNotFaked) {
  // Drop pigments from Table A.3: 5 pigments leave T and S, 4 leave T only, 3 none.
  for (int keep : {5, 4, 3}) {
    fit::PigmentSet set = fit::table_a3_pigments();
    while (static_cast<int>(set.components.size()) > keep + 1) {  // drop from the front, keep the base
      set.components.erase(set.components.begin());
      set.sigma_s_per_mm.erase(set.sigma_s_per_mm.begin());
      set.sigma_a_per_mm.erase(set.sigma_a_per_mm.begin());
    }
    const recipe::RecipeColorModel colour =
        recipe::RecipeColorModel::with_defaults(set, fit::ForwardModel{}, "D65");
    std::vector<double> x(static_cast<std::size_t>(keep), 0.001);
    const ColourJacobian j = colour_jacobian(colour, x, 10.0);
    const TranslucencyBasis b = translucency_basis(j, set, x);
    EXPECT_EQ(b.null_dimension, keep - j.rank);
    EXPECT_EQ(j.rank, 3);
    EXPECT_EQ(b.t.has_value(), keep >= 4) << keep;
    EXPECT_EQ(b.s.has_value(), keep >= 5) << keep;
    EXPECT_FALSE(b.r.has_value()) << keep;
    EXPECT_NE(b.r_reason.find("R needs 6 pigments"), std::string::npos) << b.r_reason;
    if (!b.s) {
      EXPECT_NE(b.s_reason.find("S needs 5 pigments"), std::string::npos) << b.s_reason;
    }
    if (!b.t) {
      EXPECT_FALSE(b.t_reason.empty());
    }
  }
}

TEST(Gamut, EdgesAreReportedWithTheReason) {
  const fit::PigmentSet set = fit::table_a3_pigments();
  GamutLimits limits;
  recipe::Recipe r = six_pigment_recipe();
  EXPECT_FALSE(infeasibility(set, r, limits).has_value());
  r.concentrations["red"] = -1e-4;
  auto why = infeasibility(set, r, limits);
  ASSERT_TRUE(why);
  EXPECT_EQ(*why, "pigment 'red' = -0.0001: below 0");
  r = six_pigment_recipe();
  r.concentrations["white"] = 0.0513;
  why = infeasibility(set, r, limits);
  ASSERT_TRUE(why);
  EXPECT_EQ(*why, "pigment 'white' = 0.0513: above the master batch's 0.05");
  // The smallest weighing: a 20 g sample cannot hold 10 g weighings of six pigment dilutions.
  r = six_pigment_recipe();
  limits.dilution.sample_g = 20.0;
  why = infeasibility(set, r, limits);
  ASSERT_TRUE(why);
  EXPECT_EQ(why->rfind("weighing plan: ", 0), 0u) << *why;
  limits.check_weighing = false;
  EXPECT_FALSE(infeasibility(set, r, limits).has_value());
  r.concentrations["gold"] = 0.001;
  EXPECT_THROW(infeasibility(set, r, limits), Error);
}

}  // namespace
}  // namespace appfab::editor
