// Measurement / Database JSON (docs/formats.md, "appfab.measurement" and "appfab.database").
#include "appfab/io/measurement.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"

namespace appfab {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw Error(ErrorCode::kFormat, field + ": " + why);
}

// Built with a stream: GCC 12 at -O3 warns falsely (-Wrestrict) on "[" + std::to_string(i).
std::string idx(std::size_t i) {
  std::ostringstream os;
  os << '[' << i << ']';
  return os.str();
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

void validate_band(const BandMeasurement& b, const std::string& ctx) {
  if (!std::isfinite(b.centre_nm) || b.centre_nm <= 0)
    fail(ctx + ".centre_nm", num(b.centre_nm) + ": must be > 0");
  // ρ̄ of eq. 3.6 is an inside-to-inside reflectance in basic radiance (optics/rho_table.h): a white
  // semi-infinite silicone reaches 1/(1 − 2C1(1/η)) = 1.085, so the bound is 2, not 1.
  if (!std::isfinite(b.rho) || b.rho < 0 || b.rho >= 2)
    fail(ctx + ".rho", num(b.rho) + ": must be in [0, 2)");
  if (!std::isfinite(b.rho_sigma) || b.rho_sigma < 0)
    fail(ctx + ".rho_sigma", num(b.rho_sigma) + ": must be finite and >= 0");
  const std::size_t n = b.r_mm.size();
  if (b.profile.size() != n)
    fail(ctx + ".profile.value",
         "length " + std::to_string(b.profile.size()) + ", expected " + std::to_string(n));
  if (b.profile_sigma.size() != n)
    fail(ctx + ".profile.sigma",
         "length " + std::to_string(b.profile_sigma.size()) + ", expected " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    const std::string at = idx(i);
    if (!std::isfinite(b.r_mm[i]) || b.r_mm[i] < 0)
      fail(ctx + ".profile.r_mm" + at, num(b.r_mm[i]) + ": must be >= 0");
    if (i > 0 && !(b.r_mm[i] > b.r_mm[i - 1]))
      fail(ctx + ".profile.r_mm" + at, num(b.r_mm[i]) + ": must be strictly increasing");
    if (!std::isfinite(b.profile[i])) fail(ctx + ".profile.value" + at, "must be finite");
    if (!std::isfinite(b.profile_sigma[i]) || b.profile_sigma[i] < 0)
      fail(ctx + ".profile.sigma" + at, num(b.profile_sigma[i]) + ": must be finite and >= 0");
  }
  if (b.fit_range_mm) {
    const auto& r = *b.fit_range_mm;
    if (!std::isfinite(r[0]) || !std::isfinite(r[1]) || r[0] < 0 || !(r[0] < r[1]))
      fail(ctx + ".fit_range_mm", "[" + num(r[0]) + ", " + num(r[1]) + "]: must satisfy 0 <= r0 < r1");
  }
}

// The fields of a measurement, not yet validated as a whole. Messages name the field path only: the
// callers add the file (with_file_context).
Measurement measurement_fields(const JsonField& doc) {
  check_header(doc, "appfab.measurement", kMeasurementFormatVersion);
  Measurement m;
  m.sample = doc.text_or("sample", m.sample);
  const JsonField d = doc["thickness_mm"];
  m.thickness_mm = d.is_null() ? std::numeric_limits<double>::infinity() : d.number();
  m.eta = doc.number_or("eta", m.eta);
  m.fibre_diameter_mm = doc.number_or("fibre_diameter_mm", m.fibre_diameter_mm);
  const JsonField bands = doc["bands"];
  for (std::size_t i = 0; i < bands.size(); ++i) {
    const JsonField jb = bands[i];
    BandMeasurement b;
    b.centre_nm = jb["centre_nm"].number();
    b.rho = jb["rho"].number();
    b.rho_sigma = jb.number_or("rho_sigma", 0.0);
    if (const auto p = jb.find("profile"); p && !p->is_null()) {
      b.r_mm = (*p)["r_mm"].numbers();
      b.profile = (*p)["value"].numbers();
      if (const auto sigma = p->find("sigma"))
        b.profile_sigma = sigma->numbers();
      else
        b.profile_sigma.assign(b.r_mm.size(), 0.0);
    }
    if (const auto r = jb.find("fit_range_mm"); r && !r->is_null()) {
      const auto v = r->numbers();
      if (v.size() != 2) r->fail("must hold two numbers [r0, r1]");
      b.fit_range_mm = std::array<double, 2>{v[0], v[1]};
    }
    m.bands.push_back(std::move(b));
  }
  if (const auto p = doc.find("provenance")) m.provenance = p->object().json();
  return m;
}

Measurement parse_measurement(const json& j) {
  const std::string no_file;
  Measurement m = measurement_fields(JsonField(j, no_file));
  m.validate();
  return m;
}

template <typename F>
auto with_file_context(const std::string& path, F&& f) {
  try {
    return f();
  } catch (const Error& e) {
    if (e.code() == ErrorCode::kIo) throw;
    throw Error(e.code(), "'" + path + "': " + e.what());
  } catch (const json::exception& e) {
    throw Error(ErrorCode::kFormat, "'" + path + "': invalid JSON: " + e.what());
  }
}

}  // namespace

std::vector<double> Measurement::band_centres_nm() const {
  std::vector<double> c;
  for (const auto& b : bands) c.push_back(b.centre_nm);
  return c;
}

void Measurement::validate() const {
  if (!(thickness_mm > 0) || std::isnan(thickness_mm))
    fail("thickness_mm", num(thickness_mm) + ": must be > 0 (or null for semi-infinite)");
  if (!std::isfinite(eta) || eta <= 1.0 || eta > 3.0) fail("eta", num(eta) + ": must be in (1, 3]");
  if (!std::isfinite(fibre_diameter_mm) || fibre_diameter_mm < 0 || fibre_diameter_mm > 100)
    fail("fibre_diameter_mm", num(fibre_diameter_mm) + ": must be in [0, 100] (0: a pencil beam)");
  if (bands.empty()) fail("bands", "must hold at least one band");
  for (std::size_t i = 0; i < bands.size(); ++i) validate_band(bands[i], "bands[" + std::to_string(i) + "]");
  if (!provenance.is_object()) fail("provenance", "must be an object");
}

void to_json(nlohmann::json& j, const Measurement& m) {
  m.validate();
  j = json::object();
  j["format"] = "appfab.measurement";
  j["version"] = kMeasurementFormatVersion;
  j["sample"] = m.sample;
  j["thickness_mm"] = std::isinf(m.thickness_mm) ? json(nullptr) : json(m.thickness_mm);
  j["eta"] = m.eta;
  if (m.fibre_diameter_mm > 0) j["fibre_diameter_mm"] = m.fibre_diameter_mm;
  j["bands"] = json::array();
  for (const auto& b : m.bands) {
    json jb = {{"centre_nm", b.centre_nm},
               {"rho", b.rho},
               {"rho_sigma", b.rho_sigma},
               {"profile", {{"r_mm", b.r_mm}, {"value", b.profile}, {"sigma", b.profile_sigma}}}};
    if (b.fit_range_mm) jb["fit_range_mm"] = {(*b.fit_range_mm)[0], (*b.fit_range_mm)[1]};
    j["bands"].push_back(std::move(jb));
  }
  j["provenance"] = m.provenance;
}

void from_json(const nlohmann::json& j, Measurement& m) { m = parse_measurement(j); }

Measurement read_measurement(const std::string& path) {
  const json doc = read_json_file(path);
  return with_file_context(path, [&] { return parse_measurement(doc); });
}

void write_measurement(const std::string& path, const Measurement& m) {
  json j;
  to_json(j, m);
  write_file_atomic(path, j.dump(1) + "\n");
}

// ---------------------------------------------------------------------------------------------
// Database

int Database::component_index(const std::string& name) const {
  for (std::size_t p = 0; p < components.size(); ++p)
    if (components[p] == name) return static_cast<int>(p);
  throw Error(ErrorCode::kNotFound, "component '" + name + "' is not in the database's components");
}

std::vector<std::vector<double>> Database::concentration_matrix() const {
  const int base_index = component_index(base);
  std::vector<std::vector<double>> c(samples.size(), std::vector<double>(components.size(), 0.0));
  for (std::size_t m = 0; m < samples.size(); ++m) {
    double others = 0.0;
    bool base_given = false;
    for (const auto& [name, value] : samples[m].concentrations) {
      const int p = component_index(name);
      c[m][p] = value;
      if (p == base_index)
        base_given = true;
      else
        others += value;
    }
    if (!base_given) c[m][base_index] = 1.0 - others;
  }
  return c;
}

void Database::validate() const {
  if (components.empty()) fail("components", "must name at least the base");
  for (std::size_t p = 0; p < components.size(); ++p) {
    if (components[p].empty()) fail("components[" + std::to_string(p) + "]", "empty name");
    for (std::size_t q = 0; q < p; ++q)
      if (components[q] == components[p]) fail("components", "'" + components[p] + "' is listed twice");
  }
  bool has_base = false;
  for (const auto& c : components) has_base |= c == base;
  if (!has_base) fail("base", "'" + base + "' is not one of the components");
  if (samples.empty()) fail("samples", "must hold at least one sample");
  for (std::size_t m = 0; m < samples.size(); ++m) {
    const std::string ctx = "samples[" + std::to_string(m) + "]";
    const auto& s = samples[m];
    double total = 0.0;
    for (const auto& [name, value] : s.concentrations) {
      bool known = false;
      for (const auto& c : components) known |= c == name;
      if (!known) fail(ctx + ".concentrations." + name, "not one of the database's components");
      if (!std::isfinite(value) || value < 0 || value > 1)
        fail(ctx + ".concentrations." + name, num(value) + ": must be in [0, 1]");
      total += value;
    }
    if (!s.concentrations.count(base) && total > 1.0 + 1e-9)
      fail(ctx + ".concentrations", "pigments sum to " + num(total) + " > 1");
    try {
      s.measurement.validate();
    } catch (const Error& e) {
      fail(ctx + ".measurement", e.what());
    }
    if (s.measurement.bands.size() != samples[0].measurement.bands.size())
      fail(ctx + ".measurement.bands", "has " + std::to_string(s.measurement.bands.size()) +
                                           " bands, samples[0] has " +
                                           std::to_string(samples[0].measurement.bands.size()));
    for (std::size_t b = 0; b < s.measurement.bands.size(); ++b)
      if (std::abs(s.measurement.bands[b].centre_nm - samples[0].measurement.bands[b].centre_nm) > 0.5)
        fail(ctx + ".measurement.bands[" + std::to_string(b) + "].centre_nm",
             num(s.measurement.bands[b].centre_nm) + " differs from samples[0]'s " +
                 num(samples[0].measurement.bands[b].centre_nm));
  }
}

void to_json(nlohmann::json& j, const Database& db) {
  db.validate();
  j = json::object();
  j["format"] = "appfab.database";
  j["version"] = kDatabaseFormatVersion;
  j["components"] = db.components;
  j["base"] = db.base;
  j["samples"] = json::array();
  for (const auto& s : db.samples) {
    json js = {{"name", s.name}, {"dilution_set", s.dilution_set}, {"concentrations", s.concentrations}};
    to_json(js["measurement"], s.measurement);
    j["samples"].push_back(std::move(js));
  }
  j["provenance"] = db.provenance;
}

namespace {
Database parse_database(const JsonField& doc, const std::string& folder) {
  check_header(doc, "appfab.database", kDatabaseFormatVersion);
  Database db;
  db.components = doc["components"].texts();
  db.base = doc.text_or("base", db.base);
  const JsonField samples = doc["samples"];
  for (std::size_t m = 0; m < samples.size(); ++m) {
    const JsonField js = samples[m];
    DatabaseSample s;
    const JsonField conc = js["concentrations"];
    if (!conc.json().is_object()) conc.fail("must be an object {component: fraction}");
    for (auto it = conc.json().begin(); it != conc.json().end(); ++it)
      s.concentrations[it.key()] = conc[it.key()].number();
    s.dilution_set = js.text_or("dilution_set", s.dilution_set);
    if (const auto jm = js.find("measurement")) {
      s.measurement = measurement_fields(*jm);  // validated with the database
    } else if (const auto file = js.find("measurement_file")) {
      std::filesystem::path p = file->text();
      if (p.is_relative() && !folder.empty()) p = std::filesystem::path(folder) / p;
      s.measurement = read_measurement(p.string());
    } else {
      fail(js.path(), "needs 'measurement' or 'measurement_file'");
    }
    s.name = js.text_or("name", s.measurement.sample);
    db.samples.push_back(std::move(s));
  }
  if (const auto p = doc.find("provenance")) db.provenance = p->object().json();
  db.validate();
  return db;
}
}  // namespace

void from_json(const nlohmann::json& j, Database& db) {
  const std::string no_file;
  db = parse_database(JsonField(j, no_file), "");
}

namespace {
Database parse_database(const json& j, const std::string& folder) {
  const std::string no_file;
  return parse_database(JsonField(j, no_file), folder);
}
}  // namespace

Database read_database(const std::string& path) {
  const json doc = read_json_file(path);
  const std::string folder = std::filesystem::path(path).parent_path().string();
  return with_file_context(path, [&] { return parse_database(doc, folder); });
}

void write_database(const std::string& path, const Database& db) {
  json j;
  to_json(j, db);
  write_file_atomic(path, j.dump(1) + "\n");
}

}  // namespace appfab
