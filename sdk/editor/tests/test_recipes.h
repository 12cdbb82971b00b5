// Shared fixtures of the editor tests: the spec's Table A.3 pigments (six pigments + base, three
// bands) and a recipe that uses all six, so that the colour Jacobian (3 × 6) has a 3-D null space.
#pragma once

#include "appfab/editor/editor.h"
#include "appfab/fit/pigments.h"
#include "appfab/recipe/recipe.h"

namespace appfab::editor::testing {

inline recipe::Recipe six_pigment_recipe(double thickness_mm = 10.0) {
  recipe::Recipe r;
  r.name = "six";
  r.concentrations = {{"white", 0.01},   {"yellow", 0.002}, {"red", 0.001},
                      {"green", 0.0008}, {"blue", 0.0006},  {"black", 0.0002}};
  r.thickness_mm = thickness_mm;
  return r;
}

}  // namespace appfab::editor::testing
