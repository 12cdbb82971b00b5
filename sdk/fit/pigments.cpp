// PigmentSet: the Σ matrix (eq. 3.11, 3.12), mixing (eq. 3.13/3.14) and its JSON ("appfab.pigments").
#include "appfab/fit/pigments.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"

namespace appfab::fit {
namespace {
using nlohmann::json;

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw Error(ErrorCode::kFormat, field + ": " + why);
}

std::vector<std::vector<double>> matrix(const JsonField& j, std::size_t rows, std::size_t cols) {
  if (!j.json().is_array() || j.size() != rows)
    j.fail("must be an array of " + std::to_string(rows) + " rows");
  std::vector<std::vector<double>> out(rows);
  for (std::size_t p = 0; p < rows; ++p) out[p] = j[p].numbers(cols);
  return out;
}
}  // namespace

int PigmentSet::index(const std::string& name) const {
  for (std::size_t p = 0; p < components.size(); ++p)
    if (components[p] == name) return static_cast<int>(p);
  throw Error(ErrorCode::kNotFound, "pigment '" + name + "' is not in the pigment set");
}

std::vector<double> PigmentSet::concentration_vector(const std::map<std::string, double>& pigments) const {
  std::vector<double> c(components.size(), 0.0);
  const int b = base_index();
  double sum = 0.0;
  for (const auto& [name, v] : pigments) {
    const int p = index(name);
    if (p == b) continue;
    require(std::isfinite(v) && v >= 0 && v <= 1, "concentration of '" + name + "'", v,
            "must be a fraction in [0, 1]");
    c[p] = v;
    sum += v;
  }
  // The base is what is left: pigment fractions above 1 in all would leave a negative base.
  require(sum <= 1 + 1e-12, "sum of the pigment concentrations", sum,
          "must be at most 1 (the base '" + base + "' takes 1 - sum)");
  c[b] = std::max(0.0, 1.0 - sum);
  return c;
}

MixedParameters PigmentSet::mix(const std::vector<double>& c, std::size_t band) const {
  require(c.size() == components.size(),
          "PigmentSet::mix: concentration vector length differs from components");
  require(band < num_bands(), "PigmentSet::mix: band index out of range");
  MixedParameters m;
  for (std::size_t p = 0; p < c.size(); ++p) {
    m.sigma_s_per_mm += c[p] * sigma_s_per_mm[p][band];  // eq. 3.13
    m.sigma_a_per_mm += c[p] * sigma_a_per_mm[p][band];
  }
  return m;
}

void PigmentSet::validate() const {
  if (components.empty()) fail("components", "must not be empty");
  bool has_base = false;
  for (const auto& c : components) has_base |= c == base;
  if (!has_base) fail("base", "'" + base + "' is not one of the components");
  if (band_centres_nm.empty()) fail("band_centres_nm", "must hold at least one band");
  for (auto* m : {&sigma_s_per_mm, &sigma_a_per_mm}) {
    const char* name = m == &sigma_s_per_mm ? "sigma_s_per_mm" : "sigma_a_per_mm";
    if (m->size() != components.size()) fail(name, "needs one row per component");
    for (std::size_t p = 0; p < m->size(); ++p) {
      if ((*m)[p].size() != num_bands())
        fail(std::string(name) + "[" + components[p] + "]", "needs one value per band");
      for (double v : (*m)[p])
        if (!std::isfinite(v) || v < 0) {
          std::ostringstream os;
          os << v << ": must be finite and >= 0";
          fail(std::string(name) + "[" + components[p] + "]", os.str());
        }
    }
  }
}

PigmentSet table_a3_pigments() {
  // Spec Table A.3 (appendix A): reduced scattering σs and absorption σa per band (blue, green, red),
  // in inverse scene units, which we read as 1/mm (the synthetic samples are 30 units thick, §3.9.1).
  PigmentSet s;
  s.components = {"white", "yellow", "red", "green", "blue", "black", "base"};
  s.band_centres_nm = {465.0, 530.0, 630.0};
  s.sigma_s_per_mm = {{1100, 900, 800}, {0, 85, 55}, {2, 0.01, 170}, {0.01, 220, 0.001},
                      {50, 0.01, 0},    {0.1, 0, 3}, {1e-4, 2e-6, 0}};
  s.sigma_a_per_mm = {{0.001, 0.002, 0.002}, {25, 0.4, 0},    {500, 1100, 10},      {25, 20, 270},
                      {40, 140, 1100},       {350, 360, 340}, {0.001, 0.001, 0.001}};
  s.diagnostics = {{"source", "spec Table A.3 (synthetic pigments of §3.9.1)"}};
  return s;
}

void to_json(nlohmann::json& j, const PigmentSet& p) {
  p.validate();
  j = {{"format", "appfab.pigments"},          {"version", kPigmentsFormatVersion},
       {"components", p.components},           {"base", p.base},
       {"band_centres_nm", p.band_centres_nm}, {"sigma_s_per_mm", p.sigma_s_per_mm},
       {"sigma_a_per_mm", p.sigma_a_per_mm},   {"diagnostics", p.diagnostics}};
}

// Messages name the field path; read_pigments adds the file.
void from_json(const nlohmann::json& j, PigmentSet& out) {
  const std::string no_file;
  const JsonField doc(j, no_file);
  check_header(doc, "appfab.pigments", kPigmentsFormatVersion);
  PigmentSet p;
  p.components = doc["components"].texts();
  p.base = doc.text_or("base", p.base);
  p.band_centres_nm = doc["band_centres_nm"].numbers();
  p.sigma_s_per_mm = matrix(doc["sigma_s_per_mm"], p.components.size(), p.band_centres_nm.size());
  p.sigma_a_per_mm = matrix(doc["sigma_a_per_mm"], p.components.size(), p.band_centres_nm.size());
  if (j.contains("diagnostics")) p.diagnostics = j["diagnostics"];
  p.validate();
  out = std::move(p);
}

PigmentSet read_pigments(const std::string& path) {
  const json doc = read_json_file(path);
  try {
    PigmentSet p;
    from_json(doc, p);
    return p;
  } catch (const Error& e) {
    throw Error(e.code(), "'" + path + "': " + e.what());
  } catch (const json::exception& e) {
    throw Error(ErrorCode::kFormat, "'" + path + "': invalid JSON: " + e.what());
  }
}

void write_pigments(const std::string& path, const PigmentSet& p) {
  json j;
  to_json(j, p);
  write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace appfab::fit
