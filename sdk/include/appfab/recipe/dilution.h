// Hierarchical dilution plan (spec §3.8): how to weigh out one or more recipes from 5 % master
// batches by repeated halving with base silicone, merged across recipes, with every weighing in
// grams and its propagated relative concentration error.
//
// Contract
//   Inputs: recipes (pigment -> weight fraction of the cured sample, see recipe.h) and one
//   DilutionOptions. For each recipe the cured sample weighs sample_g: a pre-catalyst mix of
//   sample_g · ratio/(ratio+1) grams (base + pigment dilutions) plus sample_g/(ratio+1) grams of
//   catalyst, added last (§3.8: 1:10). Pigments whose fraction is below drop_fraction (1e-8 of the
//   sample weight, §3.8) are dropped and listed in `dropped`.
//   Each pigment p has a chain master (5 %) -> level 1 (2.5 %) -> level 2 ... ; level k has
//   concentration master_fraction / 2^k. A final mix uses, for each pigment, the most dilute level
//   whose concentration is still >= 2 · n · c'_p (c'_p the pigment's fraction of the pre-catalyst
//   mix, n the number of pigments in that mix), so the dilutions take at most half of the mix and
//   the base at least half (the spec's "roughly twice the target concentration", generalised to n
//   pigments); when that weighing would fall under min_weighing_g a more dilute level is used while
//   the mix still has room. A level is made once for every recipe that needs it (merged tree), by
//   mixing equal weights of the level above and base, each at least min_weighing_g (§3.8: 10 g).
//   Relative errors: every weighing is uncertain by ±balance_g; a step that mixes a grams of a
//   source whose concentration has relative error e_s with b grams of base has, to first order and
//   worst case, e = e_s + balance_g/a · b/(a+b) + balance_g/(a+b) (for a = b = 10 g this is 0.5 %;
//   the spec's quoted 1 % bound is balance/a + balance/b). A final mix reports e per pigment.
//   Errors: Error(kInvalidArgument) naming the option, recipe or pigment when an option is out of
//   range, a recipe needs more than the master batch holds, or a weighing cannot reach
//   min_weighing_g within sample_g. Weights are bounded (kMaxWeightG): a plan weighs on a lab
//   balance, and a sample of 1e308 g overflowed the mix weight to infinity, where the choice of
//   level never ended. A pigment needing more than kMaxDilutionLevels halvings is refused too.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "appfab/recipe/recipe.h"

namespace appfab::recipe {

// The heaviest sample, master batch or weighing a plan may name, grams (100 kg): §3.8 mixes 300 g
// samples from 1 kg master batches on a ±0.05 g balance; past 100 kg the plan is no bench plan.
inline constexpr double kMaxWeightG = 1e5;
// The most halvings of one pigment's chain (5 % / 2^60 is 4e-20, far below drop_fraction's 1e-8).
inline constexpr int kMaxDilutionLevels = 60;

struct DilutionOptions {
  double sample_g = 300.0;         // cured weight of each final sample
  double master_fraction = 0.05;   // §3.8: 5 % master batches
  double master_batch_g = 1000.0;  // §3.8: 1 kg master batches
  double min_weighing_g = 10.0;    // §3.8: at least 10 g of dilution and of base per mix
  double balance_g = 0.05;         // §3.8: ±0.05 g digital balance
  double catalyst_ratio = 10.0;    // §3.8: catalyst 1:10 (10 parts base mix : 1 part catalyst)
  double drop_fraction = 1e-8;     // §3.8: pigments below 1e-8 of the sample weight are ignored
  void validate() const;
};

struct Weighing {
  std::string what;  // "base", "catalyst", "master:<pigment>", "<pigment>@<level>"
  double g = 0.0;
};

struct DilutionStep {
  enum class Kind { kHalving, kFinal };
  Kind kind = Kind::kHalving;
  std::string id;                // "<pigment>@<level>" or "final:<recipe>"
  std::string pigment;           // halving steps
  int level = 0;                 // halving steps: concentration = master / 2^level
  double concentration = 0.0;    // halving steps: pigment weight fraction of the result
  std::vector<Weighing> inputs;  // in the order to weigh them
  double output_g = 0.0;
  double relative_error = 0.0;                    // halving: of the result's concentration
  std::map<std::string, double> achieved;         // final: pigment -> fraction of the cured sample
  std::map<std::string, double> relative_errors;  // final: pigment -> relative error of its fraction
};

struct DilutionPlan {
  DilutionOptions options;
  std::map<std::string, double> master_use_g;                // pigment -> grams of master batch consumed
  std::vector<DilutionStep> steps;                           // in execution order
  std::vector<std::pair<std::string, std::string>> dropped;  // (recipe, pigment)
  std::string to_text() const;                               // printable step list
};

DilutionPlan plan_dilutions(const std::vector<Recipe>& recipes, const DilutionOptions& options);

inline constexpr int kDilutionPlanFormatVersion = 1;
void to_json(nlohmann::json& j, const DilutionPlan& plan);  // "appfab.dilution_plan" v1

}  // namespace appfab::recipe
