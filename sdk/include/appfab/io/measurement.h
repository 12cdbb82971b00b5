// Measurement and Database — the calibrated appearance of one sample, and a set of samples with
// known pigment concentrations (spec §3.4, §3.5.1).
//
// Contract
//   A Measurement holds, per wavelength band (indexed; its centre travels with it):
//     rho, rho_sigma        the diffuse reflectance ρ̄ of eq. 3.6 (inside-to-inside convention of
//                           eq. 3.2, see optics/rho_table.h: a white semi-infinite sample reaches
//                           1.085), dimensionless, finite, rho in [0, 2), rho_sigma >= 0;
//     r_mm, profile,        the bulk scattering profile R̄_d(r) as samples: r_mm strictly
//     profile_sigma         increasing and >= 0, profile in 1/mm² relative to the calibrated incident
//                           power (finite, may be <= 0 where noise dominates), profile_sigma >= 0;
//                           the three vectors have one length (possibly 0: no profile measured);
//     fit_range_mm          optional manual override [r0, r1] (r0 < r1) of the §3.5.2 fit interval.
//   thickness_mm is > 0 or +infinity (semi-infinite; written as JSON null); eta > 1 is the
//   relative refractive index of the sample (1.41 for silicone, §3.3). fibre_diameter_mm in [0, 100]
//   is the diameter of the uniformly lit disk the profile's light entered through (the §3.4 contact
//   fibre, 1 mm); 0 (the default, and files without the field) means a pencil beam. The fitter
//   models the profile under that disk (fit/forward.h). provenance is a free JSON
//   object (instrument, date, program, software revision, or "synthetic": {...}).
//
//   A Database lists samples with the known concentrations (weight fractions in [0, 1]) of every
//   component: `components` names the pigments and the base (the base is named by `base`, default
//   "base"); a component a sample does not mention has concentration 0, except the base, which
//   defaults to 1 − (sum of the others). Each sample may name its dilution set (§3.5.1, e.g. "white",
//   "red"); the global pigment fit (§3.5.3) stages by it.
//
//   validate() throws Error(kFormat) naming the field at fault. The readers throw Error(kIo) when
//   the file cannot be read and Error(kFormat) naming the file and the field for malformed JSON,
//   NaN/non-numbers, mismatched lengths, an unknown "format" or a newer "version". The writers are
//   atomic (appfab/io/atomic_file.h) and validate first, so an invalid object never reaches disk.
//   The JSON schemas are documented in docs/formats.md ("appfab.measurement", "appfab.database").
#pragma once

#include <array>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace appfab {

struct BandMeasurement {
  double centre_nm = 0.0;
  double rho = 0.0, rho_sigma = 0.0;
  std::vector<double> r_mm, profile, profile_sigma;
  std::optional<std::array<double, 2>> fit_range_mm;
};

struct Measurement {
  std::string sample;
  double thickness_mm = std::numeric_limits<double>::infinity();  // +inf allowed, written as null
  double eta = 1.41;
  double fibre_diameter_mm = 0.0;  // source disk of the profile (§3.4 fibre); 0 = pencil beam
  std::vector<BandMeasurement> bands;
  nlohmann::json provenance = nlohmann::json::object();

  std::vector<double> band_centres_nm() const;
  void validate() const;
};

inline constexpr int kMeasurementFormatVersion = 1;
inline constexpr int kDatabaseFormatVersion = 1;

void to_json(nlohmann::json& j, const Measurement& m);
// Parses and validates; errors name the field ("bands[2].profile.sigma: length 10, expected 12").
void from_json(const nlohmann::json& j, Measurement& m);

Measurement read_measurement(const std::string& path);
void write_measurement(const std::string& path, const Measurement& m);

struct DatabaseSample {
  std::string name;                              // defaults to measurement.sample
  std::string dilution_set;                      // "" when the sample belongs to none
  std::map<std::string, double> concentrations;  // component -> weight fraction in [0, 1]
  Measurement measurement;
};

struct Database {
  std::vector<std::string> components;  // pigments and the base, in column order of C (eq. 3.11)
  std::string base = "base";
  std::vector<DatabaseSample> samples;
  nlohmann::json provenance = nlohmann::json::object();

  // The n_m × n_p concentration matrix C of §3.5.3, row m = samples[m], column p = components[p]
  // (missing entries 0, the base filled in as 1 − sum of the others).
  std::vector<std::vector<double>> concentration_matrix() const;
  int component_index(const std::string& name) const;  // Error(kNotFound) naming it
  void validate() const;
};

void to_json(nlohmann::json& j, const Database& db);
void from_json(const nlohmann::json& j, Database& db);

// Samples may embed their measurement ("measurement": {...}) or reference a measurement file
// ("measurement_file": "rel/or/abs.json", relative to the database file's folder).
Database read_database(const std::string& path);
// Writes every measurement inline.
void write_database(const std::string& path, const Database& db);

}  // namespace appfab
