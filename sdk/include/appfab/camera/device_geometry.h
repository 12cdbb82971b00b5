// DeviceGeometry — where things are in the measurement camera's image (spec §3.4, Fig. 3.4).
//
// Contract
//   Read from a documented JSON file ("format": "appfab.device_geometry", docs/formats.md); the
//   shipped reference bench is data/device/default.json. Nothing about the device's layout is a
//   constant in the code.
//   Pixel coordinates: x to the right, y down, pixel (x, y) covers [x, x+1) × [y, y+1); lengths on
//   the sample plane are pixel_pitch_mm per pixel (object-space pitch).
//   - sensor: width_px × height_px, bit_depth (8..16), electrons_per_dn > 0, read_noise_dn >= 0,
//     black_level_dn >= 0 (optional, default 0): the noise model of the HDR sigmas.
//   - bands: centre wavelengths (nm) of the five LED bands, indexed 0..n-1.
//   - reflectance_roi: the ≈1 cm² square at (A) averaged for L_s (eq. 3.4), lit at
//     illumination_deg (45°) and viewed at 0°.
//   - patches: the four reflectance-standard patches (D), each with its nominal reflectance
//     (used by the virtual bench only; the calibration uses radiance ratios).
//   - profile: the fibres (E) of the profile LEDs, one per band: scan line row_px; the visible
//     part of the scan line starts at x_start_px and ends before x_end_px; the fibre centre lies
//     first_visible_offset_mm (0.9 mm, §3.4) left of the first visible location (the left edge of
//     pixel x_start_px), so r_mm(x) = (x + 0.5 - x_start_px)·pitch + first_visible_offset_mm.
//     power_ratio_mm2 per band: profile-fibre power / 45° irradiance of the reflectance LED of the
//     same band (mm²), measured once per device; it puts the profile on the calibrated scale.
//     It is a per-band constant factor of R̄_d(r), and nothing downstream depends on that scale:
//     the fitting range uses the slope of log(r R̄_d) (eq. 3.8; the factor only shifts the
//     intercept, and the SNR test compares R̄_d with its sigma, scaled alike), and the profile
//     distance E (eq. 3.9) compares R_d/μ with R̄_d/μ', each divided by its own mean over the
//     fitting range, so the factor cancels exactly. The shipped value 1 is therefore assumed, not
//     calibrated (no gray-target quantity determines it: the gray target is measured at 45° only);
//     only a user reading R̄_d in absolute 1/mm² needs the measured value.
//   - leds (optional, one per band; absent in older files): each band's LED spectrum
//     (camera/led_spectrum.h), so a band is a spectrum and not only a centre wavelength. Its
//     centroid must lie within kMaxLedCentroidOffsetNm of the band's centre (a centre far from
//     its LED is a mislabelled band: Error(kFormat) naming leds[b], both wavelengths and the limit).
//   band_response(g, wavelengths_nm): the band response matrix H over a wavelength grid (strictly
//     increasing, nm): weights[b][j] ≥ 0 with Σ_j weights[b][j] = 1, so that for a reflectance
//     spectrum x sampled on the grid, Σ_j weights[b][j]·x(λ_j) is what band b measures (trapezoid
//     rule of S_b(λ)x(λ), the camera flat). Error(kInvalidArgument) when the geometry has no LED
//     spectra, the grid is not increasing, it leaves more than 0.1 % of an LED's power outside,
//     or its step inside an LED's support is coarser than half that LED's FWHM (naming the band).
//   hash() is a stable 64-bit FNV-1a hash (16 hex digits) of the canonical JSON, stored in
//   calibration and measurement files so a calibration from another device is refused. The LED
//   spectra are not part of it: the calibration (eq. 3.5) divides by a spectrally flat gray
//   target, so it stays valid when a device file gains or refines its spectra.
//   Errors: Error(kFormat) naming the file and field for missing/ill-typed fields, ROIs outside
//   the sensor, a band count mismatch; Error(kIo) when unreadable.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "appfab/camera/led_spectrum.h"

namespace appfab {
class JsonField;  // appfab/io/json_fields.h
}

namespace appfab::camera {

// A band centre may lie this far from its LED's centroid: datasheet peaks have ±2–5 nm bin
// tolerances and asymmetric spectra move the centroid a few nm more; the bands are 50 nm apart.
inline constexpr double kMaxLedCentroidOffsetNm = 10.0;

struct Roi {
  int x = 0, y = 0, width = 0, height = 0;
};

struct Patch {
  std::string name;
  Roi roi;
  double reflectance = 0.5;
};

struct Fibre {
  int band = 0;
  int row_px = 0;
};

struct DeviceGeometry {
  std::string name;
  int width_px = 0, height_px = 0, bit_depth = 12;
  double pixel_pitch_mm = 0;
  double electrons_per_dn = 1, read_noise_dn = 0;
  double black_level_dn = 0;  // the sensor's offset (DN) with no light and no exposure
  std::vector<double> band_centres_nm;
  double illumination_deg = 45;
  Roi reflectance_roi;
  std::array<Patch, 4> patches;
  double first_visible_offset_mm = 0.9;
  double fibre_diameter_mm = 1.0;
  int profile_x_start_px = 0, profile_x_end_px = 0;
  std::vector<Fibre> fibres;            // one per band
  std::vector<double> power_ratio_mm2;  // one per band
  std::vector<LedSpectrum> leds;        // one per band, or empty (no spectra known)

  int band_count() const { return static_cast<int>(band_centres_nm.size()); }
  const Fibre& fibre_for_band(int band) const;  // Error(kNotFound)
  double profile_r_mm(int x_px) const;          // distance from the fibre centre
  double fibre_centre_x_mm() const;             // in sample-plane mm from the image's left edge
  void validate(const std::string& where = "device geometry") const;  // Error(kFormat)
  // The same, naming fields under `field_prefix` ("geometry." when embedded in a session).
  void validate(const std::string& where, const std::string& field_prefix) const;
  std::string hash() const;
};

struct BandResponse {
  std::vector<double> wavelengths_nm;
  std::vector<std::vector<double>> weights;  // [band][wavelength], each row sums to 1
};
BandResponse band_response(const DeviceGeometry& g, const std::vector<double>& wavelengths_nm);

nlohmann::json to_json(const DeviceGeometry& g);
DeviceGeometry device_geometry_from_json(const nlohmann::json& j, const std::string& where);
// A geometry embedded in another document (a session's "geometry"), named by its field path.
DeviceGeometry device_geometry_from_json(const JsonField& j);
DeviceGeometry load_device_geometry(const std::string& path);
// data/device/default.json (the reference bench).
DeviceGeometry default_device_geometry();

}  // namespace appfab::camera
