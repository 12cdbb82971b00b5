// PigmentSet — the matrix Σ of per-pigment reduced scattering parameters (spec eq. 3.11, 3.12) and
// the linear mixing model M = CΣ (§3.5.3, §3.5.4).
//
// Contract
//   components[p] names pigment p (the base silicone among them, named by `base`); band_centres_nm
//   names the bands. sigma_s_per_mm[p][λ] and sigma_a_per_mm[p][λ] are the reduced scattering and
//   absorption coefficients of the pure component, in 1/mm, finite and >= 0 (σt = σs + σa). The spec
//   stores (σs, σt) per band (eq. 3.12); (σs, σa) is the same linear model and makes "physical" a pair of
//   lower bounds. mix() applies eq. 3.13/3.14: σs = Σ_p c_p σs_p, σt = Σ_p c_p σt_p, α = σs/σt, with c the
//   full concentration vector (base included). Optional per-sample diagnostics (residuals, z) travel
//   in `diagnostics`.
//   validate() throws Error(kFormat) naming the field. JSON "appfab.pigments" v1 (docs/formats.md).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace appfab::fit {

struct MixedParameters {
  double sigma_s_per_mm = 0.0, sigma_a_per_mm = 0.0;
  double sigma_t_per_mm() const { return sigma_s_per_mm + sigma_a_per_mm; }
  double albedo() const { return sigma_s_per_mm / sigma_t_per_mm(); }
};

struct PigmentSet {
  std::vector<std::string> components;
  std::string base = "base";
  std::vector<double> band_centres_nm;
  std::vector<std::vector<double>> sigma_s_per_mm, sigma_a_per_mm;  // [component][band]
  nlohmann::json diagnostics = nlohmann::json::object();

  std::size_t num_bands() const { return band_centres_nm.size(); }
  int index(const std::string& name) const;  // Error(kNotFound) naming it
  int base_index() const { return index(base); }
  // Full concentration vector (components order) from pigment fractions; the base gets 1 − sum.
  // Error(kInvalidArgument) naming the pigment for a fraction outside [0, 1] (or NaN), and for
  // fractions summing above 1 (a negative base); Error(kNotFound) for an unknown pigment.
  std::vector<double> concentration_vector(const std::map<std::string, double>& pigments) const;
  MixedParameters mix(const std::vector<double>& c, std::size_t band) const;
  void validate() const;
};

// Table A.3 of the spec: the six synthetic pigments and the base (three bands, blue/green/red;
// centres 465, 530, 630 nm — the instrument's blue, green and red LEDs).
PigmentSet table_a3_pigments();

inline constexpr int kPigmentsFormatVersion = 1;
void to_json(nlohmann::json& j, const PigmentSet& p);
void from_json(const nlohmann::json& j, PigmentSet& p);
PigmentSet read_pigments(const std::string& path);
void write_pigments(const std::string& path, const PigmentSet& p);

}  // namespace appfab::fit
