// LedSpectrum — the relative spectral power distribution of one band's LED, and the band response
// over wavelength that it gives a monochrome camera (spec §3.4 footnote 1: the instrument's LEDs
// were measured with a spectrometer; Fig. 3.8 overlays their spectra).
//
// Contract
//   A spectrum is one of
//   - "gaussian": S(λ) = exp(−4 ln 2 · (λ − peak_nm)² / fwhm_nm²), from a datasheet's peak
//     wavelength and spectral half-width (FWHM); taken as zero beyond peak ± 2·FWHM, where S is
//     2⁻¹⁶ of its peak and less than 3·10⁻⁶ of the power lies outside;
//   - "table": relative power at strictly increasing wavelength_nm (≥ 2 points, values ≥ 0, some
//     > 0), linear in between, zero outside the table (a spectrometer's measurement).
//   Wavelengths in nm (> 0, finite), relative power dimensionless (any scale: only the shape
//   matters). The camera's spectral response is taken as flat over a band (the bands are 20–30 nm
//   wide; a silicon sensor's quantum efficiency changes by a few % over that); a device whose
//   camera is not flat folds its response into a "table" spectrum.
//   centroid_nm() = ∫λS dλ / ∫S dλ. part and source say which LED and where its numbers come from
//   (a datasheet, a measurement, or "nominal").
//   band_quadrature(spectrum, knots_nm): nodes λ_j and weights w_j (Σ w_j = 1, w_j ≥ 0) with
//   Σ w_j f(λ_j) ≈ ∫S f dλ / ∫S dλ — trapezoid rule on a grid of step ≤ FWHM/10 (≤ 1 nm for a
//   table) over the spectrum's support, merged with the given knots inside it (the knots of a
//   piecewise-linear sample spectrum, so a steep edge is integrated where it is).
//   Errors: Error(kFormat) from led_spectrum_from_json / validate naming the file and the field path.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace appfab {
class JsonField;  // appfab/io/json_fields.h
}

namespace appfab::camera {

struct LedSpectrum {
  std::string part;                                   // e.g. "nominal Gaussian LED"
  std::string source;                                 // datasheet / measurement / "nominal"
  std::string model = "gaussian";                     // "gaussian" | "table"
  double peak_nm = 0, fwhm_nm = 0;                    // "gaussian"
  std::vector<double> wavelength_nm, relative_power;  // "table"

  double relative_power_at(double lambda_nm) const;  // S(λ), 0 outside the support
  std::pair<double, double> support_nm() const;      // [lo, hi] where S may be > 0
  double centroid_nm() const;
  double fwhm_estimate_nm() const;  // fwhm_nm, or the table's full width at half maximum
  void validate(const std::string& where, const std::string& prefix) const;  // Error(kFormat)
};

struct BandQuadrature {
  std::vector<double> nodes_nm, weights;  // Σ weights = 1
};

BandQuadrature band_quadrature(const LedSpectrum& led, const std::vector<double>& knots_nm = {});

nlohmann::json to_json(const LedSpectrum& s);
LedSpectrum led_spectrum_from_json(const JsonField& j);  // Error(kFormat) naming the file and field path

}  // namespace appfab::camera
