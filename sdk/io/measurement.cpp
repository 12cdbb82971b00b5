// Measurement / Database JSON (docs/formats.md, "appfab.measurement" and "appfab.database").
#include "appfab/io/measurement.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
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

const json& member(const json& j, const std::string& ctx, const char* key) {
  if (!j.is_object()) fail(ctx.empty() ? "document" : ctx, "must be a JSON object");
  auto it = j.find(key);
  if (it == j.end()) fail(ctx.empty() ? key : ctx + "." + key, "missing field");
  return *it;
}

double number(const json& v, const std::string& field) {
  if (!v.is_number()) fail(field, std::string("must be a number, got ") + v.type_name());
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(field, "must be finite");
  return x;
}

std::vector<double> numbers(const json& v, const std::string& field) {
  if (!v.is_array()) fail(field, std::string("must be an array of numbers, got ") + v.type_name());
  std::vector<double> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out.push_back(number(v[i], field + idx(i)));
  return out;
}

std::string text(const json& v, const std::string& field) {
  if (!v.is_string()) fail(field, std::string("must be a string, got ") + v.type_name());
  return v.get<std::string>();
}

void check_header(const json& j, const char* format, int newest) {
  const std::string f = text(member(j, "", "format"), "format");
  if (f != format) fail("format", "'" + f + "' is not '" + format + "'");
  const json& v = member(j, "", "version");
  if (!v.is_number_integer()) fail("version", "must be an integer");
  const int version = v.get<int>();
  if (version < 1) fail("version", std::to_string(version) + " is not a valid version");
  if (version > newest)
    fail("version", std::to_string(version) + " is newer than this build reads (" + std::to_string(newest) +
                        "); update appfab");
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

Measurement parse_measurement(const json& j) {
  check_header(j, "appfab.measurement", kMeasurementFormatVersion);
  Measurement m;
  if (j.contains("sample")) m.sample = text(j["sample"], "sample");
  const json& d = member(j, "", "thickness_mm");
  m.thickness_mm = d.is_null() ? std::numeric_limits<double>::infinity() : number(d, "thickness_mm");
  if (j.contains("eta")) m.eta = number(j["eta"], "eta");
  if (j.contains("fibre_diameter_mm"))
    m.fibre_diameter_mm = number(j["fibre_diameter_mm"], "fibre_diameter_mm");
  const json& bands = member(j, "", "bands");
  if (!bands.is_array()) fail("bands", "must be an array");
  for (std::size_t i = 0; i < bands.size(); ++i) {
    const std::string ctx = "bands[" + std::to_string(i) + "]";
    const json& jb = bands[i];
    BandMeasurement b;
    b.centre_nm = number(member(jb, ctx, "centre_nm"), ctx + ".centre_nm");
    b.rho = number(member(jb, ctx, "rho"), ctx + ".rho");
    b.rho_sigma = jb.contains("rho_sigma") ? number(jb["rho_sigma"], ctx + ".rho_sigma") : 0.0;
    if (jb.contains("profile") && !jb["profile"].is_null()) {
      const json& p = jb["profile"];
      const std::string pc = ctx + ".profile";
      b.r_mm = numbers(member(p, pc, "r_mm"), pc + ".r_mm");
      b.profile = numbers(member(p, pc, "value"), pc + ".value");
      if (p.contains("sigma"))
        b.profile_sigma = numbers(p["sigma"], pc + ".sigma");
      else
        b.profile_sigma.assign(b.r_mm.size(), 0.0);
    }
    if (jb.contains("fit_range_mm") && !jb["fit_range_mm"].is_null()) {
      const auto r = numbers(jb["fit_range_mm"], ctx + ".fit_range_mm");
      if (r.size() != 2) fail(ctx + ".fit_range_mm", "must hold two numbers [r0, r1]");
      b.fit_range_mm = std::array<double, 2>{r[0], r[1]};
    }
    m.bands.push_back(std::move(b));
  }
  if (j.contains("provenance")) {
    if (!j["provenance"].is_object()) fail("provenance", "must be an object");
    m.provenance = j["provenance"];
  }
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
Database parse_database(const json& j, const std::string& folder) {
  check_header(j, "appfab.database", kDatabaseFormatVersion);
  Database db;
  const json& comps = member(j, "", "components");
  if (!comps.is_array()) fail("components", "must be an array of names");
  for (std::size_t p = 0; p < comps.size(); ++p)
    db.components.push_back(text(comps[p], "components[" + std::to_string(p) + "]"));
  if (j.contains("base")) db.base = text(j["base"], "base");
  const json& samples = member(j, "", "samples");
  if (!samples.is_array()) fail("samples", "must be an array");
  for (std::size_t m = 0; m < samples.size(); ++m) {
    const std::string ctx = "samples[" + std::to_string(m) + "]";
    const json& js = samples[m];
    DatabaseSample s;
    const json& conc = member(js, ctx, "concentrations");
    if (!conc.is_object()) fail(ctx + ".concentrations", "must be an object {component: fraction}");
    for (auto it = conc.begin(); it != conc.end(); ++it)
      s.concentrations[it.key()] = number(it.value(), ctx + ".concentrations." + it.key());
    if (js.contains("dilution_set")) s.dilution_set = text(js["dilution_set"], ctx + ".dilution_set");
    if (js.contains("measurement")) {
      try {
        s.measurement = parse_measurement(js["measurement"]);
      } catch (const Error& e) {
        fail(ctx + ".measurement", e.what());
      }
    } else if (js.contains("measurement_file")) {
      std::filesystem::path p = text(js["measurement_file"], ctx + ".measurement_file");
      if (p.is_relative() && !folder.empty()) p = std::filesystem::path(folder) / p;
      s.measurement = read_measurement(p.string());
    } else {
      fail(ctx, "needs 'measurement' or 'measurement_file'");
    }
    s.name = js.contains("name") ? text(js["name"], ctx + ".name") : s.measurement.sample;
    db.samples.push_back(std::move(s));
  }
  if (j.contains("provenance")) {
    if (!j["provenance"].is_object()) fail("provenance", "must be an object");
    db.provenance = j["provenance"];
  }
  db.validate();
  return db;
}
}  // namespace

void from_json(const nlohmann::json& j, Database& db) { db = parse_database(j, ""); }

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
