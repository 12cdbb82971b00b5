#include "appfab/color/cie.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <mutex>

#include "appfab/core/error.h"
#include "appfab/core/paths.h"

namespace appfab::color {

namespace {
SpectrumTable load(const std::string& relative, double max_step_nm) {
  SpectrumRules rules;
  rules.max_step_nm = max_step_nm;
  return read_spectrum_table(data_path(relative), rules);
}
}  // namespace

const ColourMatchingFunctions& cie1931_2deg() {
  static const ColourMatchingFunctions cmf = [] {
    const SpectrumTable t = load("color/cie1931_2deg_cmf_360_830_1nm.csv", 1.0);
    ColourMatchingFunctions c;
    c.wavelengths_nm = t.wavelengths_nm;
    c.x = t.column("xbar").values;
    c.y = t.column("ybar").values;
    c.z = t.column("zbar").values;
    if (c.wavelengths_nm.size() != 471 || c.wavelengths_nm.front() != 360 || c.wavelengths_nm.back() != 830)
      throw Error(ErrorCode::kFormat, "'" + t.path + "': expected 360-830 nm every 1 nm (471 rows)");
    return c;
  }();
  return cmf;
}

const Spectrum& cie_d65() {
  static const Spectrum s = load("color/cie_illuminant_D65_300_830_1nm.csv", 1.0).column("S_D65");
  return s;
}

const Spectrum& cie_a() {
  static const Spectrum s = load("color/cie_illuminant_A_300_830_1nm.csv", 1.0).column("S_A");
  return s;
}

namespace {
void check_temperature(double temperature_k) {
  require(temperature_k > 0, "temperature_k", temperature_k, "must be > 0");
  require(temperature_k <= kMaxPlanckTemperatureK, "temperature_k", temperature_k, "must be <= 1e6 K");
}
}  // namespace

// Planck's law, L(λ, T) = c1L λ⁻⁵ / (exp(c2 / (λ T)) − 1), with CIE 15:2004's c2.
double planck_radiance(double wavelength_nm, double temperature_k) {
  check_temperature(temperature_k);
  require(wavelength_nm > 0 && std::isfinite(wavelength_nm), "wavelength_nm", wavelength_nm, "must be > 0");
  const double lambda_m = wavelength_nm * 1e-9;
  return kPlanckC1LWm2PerSr / std::pow(lambda_m, 5) / std::expm1(kPlanckC2MK / (lambda_m * temperature_k));
}

Spectrum planck_illuminant(double temperature_k, const std::vector<double>& grid_nm) {
  check_temperature(temperature_k);
  const double at560 = planck_radiance(560.0, temperature_k);
  Spectrum s;
  s.wavelengths_nm = grid_nm;
  s.values.resize(grid_nm.size());
  for (std::size_t i = 0; i < grid_nm.size(); ++i)
    s.values[i] = 100.0 * planck_radiance(grid_nm[i], temperature_k) / at560;
  return s;
}

std::string illuminant_names() { return "D65, A, E, planck:<kelvin>"; }

Spectrum illuminant(std::string_view name) {
  std::string lower(name);
  for (char& ch : lower) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  const std::vector<double> grid = wavelength_grid(360, 830, 1);
  if (lower == "d65") return Spectrum{grid, cie_d65().sample(grid)};
  if (lower == "a") return Spectrum{grid, cie_a().sample(grid)};
  if (lower == "e") return Spectrum{grid, std::vector<double>(grid.size(), 100.0)};
  if (lower.rfind("planck:", 0) == 0) {
    std::string t = lower.substr(7);
    if (!t.empty() && t.back() == 'k') t.pop_back();
    const char* s = t.c_str();
    char* end = nullptr;
    errno = 0;
    const double kelvin = std::strtod(s, &end);
    if (t.empty() || end != s + t.size() || !std::isfinite(kelvin) || errno == ERANGE)
      throw Error(ErrorCode::kInvalidArgument,
                  "illuminant = '" + std::string(name) +
                      "': the temperature after 'planck:' is not a number of kelvin");
    return planck_illuminant(kelvin, grid);
  }
  throw Error(ErrorCode::kInvalidArgument,
              "illuminant = '" + std::string(name) + "': unknown (known: " + illuminant_names() + ")");
}

}  // namespace appfab::color
