// CIE data and illuminants: the CIE 1931 2° colour-matching functions, the standard illuminants
// D65 and A (data/color/, copied from the CIE's datasets with their source lines), the equal-energy
// illuminant E, and a Planckian (black-body) illuminant at any temperature from Planck's law.
//
// Contract
//   cie1931_2deg(): x̄, ȳ, z̄ at 360–830 nm every 1 nm (471 samples), loaded once
//   (data/color/cie1931_2deg_cmf_360_830_1nm.csv). cie_d65(), cie_a(): relative SPDs at 300–830 nm
//   every 1 nm, loaded once (S(560 nm) = 100). All are thread-safe and stay valid until exit.
//   planck_radiance(λ, T): spectral radiance of a black body, W·sr⁻¹·m⁻² per m of wavelength,
//   c1L = 2hc² = 1.191042972e-16 W·m²·sr⁻¹ and c2 = hc/k = 1.4388e-2 m·K — the c2 that CIE 15:2004
//   (illuminant A) prescribes, not CODATA's 1.438777e-2 (the two differ by 1.6e-5 relative).
//   planck_illuminant(T, grid): relative SPD at the grid, normalised to 100 at 560 nm as the CIE
//   normalises illuminants (so planck_illuminant(2856) is illuminant A).
//   illuminant(name): "D65", "A", "E" (equal energy) or "planck:<T>" / "planck:<T>K" with T in
//   kelvin; names are case-insensitive. Error(kInvalidArgument) naming the value for an unknown name,
//   for "planck:" followed by anything but a finite number, and for T <= 0 (or above 1e6 K, where
//   the 360–830 nm SPD is flat to 1e-4 and every colour computed with it is that of E's limit).
//   Planck temperature errors read "temperature_k = -5: must be > 0".
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "appfab/color/spectrum.h"

namespace appfab::color {

struct ColourMatchingFunctions {
  std::vector<double> wavelengths_nm;  // 360 ... 830, 1 nm
  std::vector<double> x, y, z;         // x̄, ȳ, z̄ (dimensionless, ȳ(555) = 1)
};

const ColourMatchingFunctions& cie1931_2deg();
const Spectrum& cie_d65();
const Spectrum& cie_a();

inline constexpr double kPlanckC1LWm2PerSr = 1.191042972e-16;  // 2hc² (CODATA 2018)
inline constexpr double kPlanckC2MK = 1.4388e-2;               // CIE 15:2004 (illuminant A's c2)
inline constexpr double kMaxPlanckTemperatureK = 1e6;

double planck_radiance(double wavelength_nm, double temperature_k);
Spectrum planck_illuminant(double temperature_k, const std::vector<double>& grid_nm);

// "D65", "A", "E", "planck:4700". Spectra sampled every 1 nm over 360–830 nm.
Spectrum illuminant(std::string_view name);
// The names illuminant() knows, for help texts: "D65, A, E, planck:<kelvin>".
std::string illuminant_names();

}  // namespace appfab::color
