// Recipe JSON ("appfab.recipe" v1, docs/formats.md).
#include "appfab/recipe/recipe.h"

#include <cmath>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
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

// Messages name the field path; read_recipe adds the file.
void from_json(const nlohmann::json& j, Recipe& r) {
  const std::string no_file;
  const JsonField doc(j, no_file);
  check_header(doc, "appfab.recipe", kRecipeFormatVersion);
  Recipe out;
  out.name = doc.text_or("name", out.name);
  const JsonField conc = doc["concentrations"];
  if (!conc.json().is_object()) conc.fail("must be an object {pigment: fraction}");
  for (auto it = j["concentrations"].begin(); it != j["concentrations"].end(); ++it)
    out.concentrations[it.key()] = conc[it.key()].number();
  out.max_fraction = doc.number_or("max_fraction", out.max_fraction);
  if (const auto t = doc.find("thickness_mm"); t && !t->is_null()) out.thickness_mm = t->number();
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
