// Recipe test helper: a recipe named `name` with the given pigment concentrations (weight fractions
// of the cured sample, by pigment name), everything else at Recipe's defaults.
#pragma once

#include <map>
#include <string>
#include <utility>

#include "appfab/recipe/recipe.h"

namespace appfab::recipe::testing {

inline Recipe make(const std::string& name, std::map<std::string, double> c) {
  Recipe r;
  r.name = name;
  r.concentrations = std::move(c);
  return r;
}

}  // namespace appfab::recipe::testing
