#include "appfab/recipe/dilution.h"

#include <gtest/gtest.h>

#include <cmath>

#include "appfab/core/error.h"
#include "make_recipe.h"

namespace appfab::recipe {
namespace {

using testing::make;

// Every step's inputs come from steps before it (or master/base/catalyst), in sufficient quantity.
void check_mass_balance(const DilutionPlan& plan) {
  std::map<std::string, double> available, used;
  for (const auto& s : plan.steps) {
    for (const auto& w : s.inputs) {
      // The catalyst is weighed on its own (1:10 of the sample), not as a dilution or base weighing.
      if (w.what != "catalyst") {
        EXPECT_GE(w.g, plan.options.min_weighing_g - 1e-9) << s.id << " " << w.what;
      }
      if (w.what == "base" || w.what == "catalyst" || w.what.rfind("master:", 0) == 0) continue;
      ASSERT_TRUE(available.count(w.what)) << s.id << " uses " << w.what << " before it is made";
      used[w.what] += w.g;
    }
    if (s.kind == DilutionStep::Kind::kHalving) available[s.id] += s.output_g;
  }
  for (const auto& [id, g] : used) EXPECT_LE(g, available[id] + 1e-9) << id;
}

TEST(Dilution, SinglePigmentFollowsTheHalvingRule) {
  const DilutionPlan plan = plan_dilutions({make("t", {{"red", 1e-4}})}, DilutionOptions{});
  // 300 g sample -> 272.73 g mix + 27.27 g catalyst; red is 1.1e-4 of the mix; the most dilute
  // level >= 2 * 1.1e-4 is 5 % / 2^7 = 3.906e-4 (2^8 would give 1.95e-4 < 2.2e-4).
  ASSERT_EQ(plan.steps.size(), 8u);
  const auto& fin = plan.steps.back();
  EXPECT_EQ(fin.kind, DilutionStep::Kind::kFinal);
  EXPECT_EQ(fin.inputs[0].what, "red@7");
  EXPECT_NEAR(fin.inputs[0].g, 1e-4 * 300.0 / (0.05 / 128), 1e-9);
  EXPECT_EQ(fin.inputs.back().what, "catalyst");
  EXPECT_NEAR(fin.inputs.back().g, 300.0 / 11.0, 1e-12);
  EXPECT_NEAR(fin.achieved.at("red"), 1e-4, 1e-15);
  double total = 0;
  for (const auto& w : fin.inputs) total += w.g;
  EXPECT_NEAR(total, 300.0, 1e-9);
  for (int k = 1; k <= 7; ++k) EXPECT_DOUBLE_EQ(plan.steps[k - 1].concentration, 0.05 / std::pow(2.0, k));
  check_mass_balance(plan);
}

TEST(Dilution, RelativeErrorOfATenPlusTenGramHalvingIsHalfAPercent) {
  // The deepest level only needs 10+10 g when the final mix takes <= 20 g of it.
  DilutionOptions o;
  o.sample_g = 50;  // white is 0.011 of the 45.45 g mix: level 1 (2.5 %), 20 g of it
  const DilutionPlan plan = plan_dilutions({make("t", {{"white", 0.01}})}, o);
  const auto& s = plan.steps.front();
  ASSERT_EQ(s.kind, DilutionStep::Kind::kHalving);
  EXPECT_NEAR(s.inputs[0].g, 10.0, 1e-12);
  // e = 0.05/10 * 10/20 + 0.05/20 = 0.005
  EXPECT_NEAR(s.relative_error, 0.005, 1e-12);
  check_mass_balance(plan);
}

TEST(Dilution, MergesSharedLevelsAcrossRecipes) {
  const DilutionPlan plan = plan_dilutions(
      {make("a", {{"red", 1e-4}, {"white", 2e-3}}), make("b", {{"red", 1.05e-4}})}, DilutionOptions{});
  int red_steps = 0, finals = 0;
  for (const auto& s : plan.steps) {
    if (s.kind == DilutionStep::Kind::kHalving && s.pigment == "red") ++red_steps;
    if (s.kind == DilutionStep::Kind::kFinal) ++finals;
  }
  EXPECT_EQ(finals, 2);
  // a (two pigments: 2n = 4) uses red@6, b uses red@7: one chain of 7 levels serves both.
  EXPECT_EQ(red_steps, 7);
  check_mass_balance(plan);
  for (const auto& s : plan.steps) {
    if (s.kind != DilutionStep::Kind::kFinal) continue;
    for (const auto& [p, c] : s.achieved) EXPECT_GT(c, 0.0) << p;
  }
  EXPECT_NEAR(plan.steps.back().achieved.at("red"), 1.05e-4, 1e-15);
  const std::string text = plan.to_text();
  EXPECT_NE(text.find("final:a"), std::string::npos);
  EXPECT_NE(text.find("catalyst"), std::string::npos);
  nlohmann::json j;
  to_json(j, plan);
  EXPECT_EQ(j["format"], "appfab.dilution_plan");
  EXPECT_EQ(j["steps"].size(), plan.steps.size());
}

TEST(Dilution, DropsNegligiblePigmentsAndRejectsImpossibleRecipes) {
  const DilutionPlan plan = plan_dilutions({make("t", {{"red", 1e-4}, {"black", 5e-9}})}, DilutionOptions{});
  ASSERT_EQ(plan.dropped.size(), 1u);
  EXPECT_EQ(plan.dropped[0].second, "black");
  EXPECT_FALSE(plan.steps.back().achieved.count("black"));
  try {
    plan_dilutions({make("x", {{"red", 0.049}})}, DilutionOptions{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("red"), std::string::npos);
  }
  DilutionOptions bad;
  bad.sample_g = -1;
  EXPECT_THROW(plan_dilutions({make("t", {{"red", 1e-4}})}, bad), Error);
}

}  // namespace
}  // namespace appfab::recipe
