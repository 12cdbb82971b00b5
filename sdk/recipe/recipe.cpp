// Recipe JSON ("appfab.recipe" v1, docs/formats.md).
#include "appfab/recipe/recipe.h"

#include <cmath>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_file.h"

namespace appfab::recipe {
namespace {
using nlohmann::json;

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw Error(ErrorCode::kFormat, field + ": " + why);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

double number(const json& v, const std::string& field) {
  if (!v.is_number()) fail(field, std::string("must be a number, got ") + v.type_name());
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(field, "must be finite");
  return x;
}
}  // namespace

void Recipe::validate() const {
  if (!(max_fraction > 0 && max_fraction <= 1))
    fail("max_fraction", num(max_fraction) + ": must be in (0, 1]");
  double total = 0.0;
  for (const auto& [pigment, c] : concentrations) {
    if (pigment.empty()) fail("concentrations", "empty pigment name");
    if (!std::isfinite(c) || c < 0 || c > max_fraction)
      fail("concentrations." + pigment, num(c) + ": must be in [0, " + num(max_fraction) + "]");
    total += c;
  }
  if (total > 1.0) fail("concentrations", "pigments sum to " + num(total) + " > 1");
  if (std::isnan(thickness_mm) || !(thickness_mm > 0))
    fail("thickness_mm", num(thickness_mm) + ": must be > 0 (or null for semi-infinite)");
  if (!prediction.is_object()) fail("prediction", "must be an object");
  if (!provenance.is_object()) fail("provenance", "must be an object");
}

void to_json(nlohmann::json& j, const Recipe& r) {
  r.validate();
  j = {{"format", "appfab.recipe"},
       {"version", kRecipeFormatVersion},
       {"name", r.name},
       {"concentrations", r.concentrations},
       {"max_fraction", r.max_fraction},
       {"thickness_mm", std::isinf(r.thickness_mm) ? json(nullptr) : json(r.thickness_mm)},
       {"prediction", r.prediction},
       {"provenance", r.provenance}};
}

void from_json(const nlohmann::json& j, Recipe& r) {
  if (!j.is_object()) fail("document", "must be a JSON object");
  if (!j.contains("format") || !j["format"].is_string() || j["format"].get<std::string>() != "appfab.recipe")
    fail("format", "must be 'appfab.recipe'");
  if (!j.contains("version") || !j["version"].is_number_integer())
    fail("version", "missing or not an integer");
  const int version = j["version"].get<int>();
  if (version < 1 || version > kRecipeFormatVersion)
    fail("version", std::to_string(version) +
                        " is not supported (newest: " + std::to_string(kRecipeFormatVersion) + ")");
  Recipe out;
  if (j.contains("name")) {
    if (!j["name"].is_string()) fail("name", "must be a string");
    out.name = j["name"].get<std::string>();
  }
  if (!j.contains("concentrations") || !j["concentrations"].is_object())
    fail("concentrations", "missing or not an object {pigment: fraction}");
  for (auto it = j["concentrations"].begin(); it != j["concentrations"].end(); ++it)
    out.concentrations[it.key()] = number(it.value(), "concentrations." + it.key());
  if (j.contains("max_fraction")) out.max_fraction = number(j["max_fraction"], "max_fraction");
  if (j.contains("thickness_mm") && !j["thickness_mm"].is_null())
    out.thickness_mm = number(j["thickness_mm"], "thickness_mm");
  if (j.contains("prediction")) out.prediction = j["prediction"];
  if (j.contains("provenance")) out.provenance = j["provenance"];
  out.validate();
  r = std::move(out);
}

Recipe read_recipe(const std::string& path) {
  const json doc = read_json_file(path);
  try {
    Recipe r;
    from_json(doc, r);
    return r;
  } catch (const Error& e) {
    throw Error(e.code(), "'" + path + "': " + e.what());
  } catch (const json::exception& e) {
    throw Error(ErrorCode::kFormat, "'" + path + "': invalid JSON: " + e.what());
  }
}

void write_recipe(const std::string& path, const Recipe& r) {
  json j;
  to_json(j, r);
  write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace appfab::recipe
