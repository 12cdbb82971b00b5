#include "appfab/editor/gamut.h"

#include <cstdio>

#include "appfab/core/error.h"

namespace appfab::editor {

namespace {
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

void GamutLimits::validate() const { dilution.validate(); }

std::optional<std::string> infeasibility(const fit::PigmentSet& pigments, const recipe::Recipe& recipe,
                                         const GamutLimits& limits) {
  double sum = 0.0;
  for (const auto& [name, value] : recipe.concentrations) {
    pigments.index(name);  // Error(kNotFound) naming an unknown pigment
    if (!(value >= 0.0)) return "pigment '" + name + "' = " + num(value) + ": below 0";
    if (value > recipe.max_fraction)
      return "pigment '" + name + "' = " + num(value) + ": above the master batch's " +
             num(recipe.max_fraction);
    sum += value;
  }
  if (sum > 1.0) return "pigments sum to " + num(sum) + ": above 1";
  if (limits.check_weighing) {
    try {
      recipe::plan_dilutions({recipe}, limits.dilution);  // §3.8: the smallest weighing, master batch use
    } catch (const Error& e) {
      return std::string("weighing plan: ") + e.what();
    }
  }
  return std::nullopt;
}

}  // namespace appfab::editor
