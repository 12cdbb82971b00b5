// The editor's gamut (spec §3.7, §3.8): the set of pigment fractions a lab can mix. A variation outside
// it is reported as unavailable with the reason; nothing is clamped.
//
// Contract
//   infeasibility(pigments, recipe, limits) returns std::nullopt for a mixable recipe, else one
//   sentence naming the first constraint broken and the value at fault:
//     - every fraction ≥ 0                      "pigment 'red' = -0.00012: below 0"
//     - every fraction ≤ recipe.max_fraction   "pigment 'white' = 0.0513: above the master batch's 0.05"
//       (the §3.8 master batch, 5 % unless the recipe says otherwise)
//     - Σ fractions ≤ 1                         "pigments sum to 1.2: above 1"
//     - the dilution planner (recipe/dilution.h, limits.dilution) can weigh it out: its minimum
//       weighing (10 g, §3.8) and master batch capacity; the planner's own message follows
//       "weighing plan: ".
//   limits.check_weighing = false skips the planner (used where only the fractions matter).
//   GamutLimits::validate() checks the dilution options (recipe::DilutionOptions::validate).
#pragma once

#include <optional>
#include <string>

#include "appfab/fit/pigments.h"
#include "appfab/recipe/dilution.h"
#include "appfab/recipe/recipe.h"

namespace appfab::editor {

struct GamutLimits {
  recipe::DilutionOptions dilution;  // §3.8 defaults: 300 g samples, 10 g smallest weighing
  bool check_weighing = true;
  void validate() const;
};

std::optional<std::string> infeasibility(const fit::PigmentSet& pigments, const recipe::Recipe& recipe,
                                         const GamutLimits& limits);

}  // namespace appfab::editor
