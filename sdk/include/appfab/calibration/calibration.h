// Calibration — from HDR images to the calibrated ρ̄ and R̄_d(r) of spec §3.4 (eq. 3.3–3.6).
//
// Contract
//   Radiances are HDR rates in DN per second (capture/hdr.h), averaged over a ROI of the device
//   geometry (camera/device_geometry.h). Per band λ:
//   - The one-time gray-target run (eq. 3.5) stores L_c^λ (the gray target's radiance in the
//     reflectance ROI), the target's reported reflectance ρ_c^λ(0°, 45°) and the four patches'
//     radiances P_c,i^λ in a Calibration file ("format": "appfab.calibration", docs/formats.md),
//     together with the device serial and the device-geometry hash it was made on.
//   - LED drift: a run's LED intensity relative to the calibration run is
//       s^λ = (1/4) Σ_i P_i^λ / P_c,i^λ                       (§3.4, "average radiance ratio")
//   - ρ̄^λ = ρ_c^λ / (F_t(0°) F_t(45°)) · L_s^λ / (s^λ L_c^λ)     (eq. 3.6, inside-to-inside ρ as in
//     eq. 3.2 and the optics ρ table), F_t for the sample's η (fresnel_product(eta)).
//   - Profile: the scan line of the band's fibre, r_mm from the fibre centre (DeviceGeometry::
//     profile_r_mm), value = rate / (s^λ · K^λ · power_ratio_mm2^λ) in 1/mm² relative to the
//     calibrated incident power, with K^λ = L_c^λ / ρ_c^λ the rate of an ideal white Lambertian
//     reflector under the 45° LED. sigma from the HDR noise model through the same scale.
//   - Fitting range (Fig. 3.5, §3.5.2): optics::find_fit_range (optics/fit_range.h, the one rule and
//     its defaults, shared with the fitter) over the profile; an explicit override wins.
//   Errors: Error(kInvalidArgument) for bad options or mismatched sizes; Error(kNumerical) when a
//   region is clipped in every exposure or a radiance is not positive (saturated or dark patch);
//   Error(kFormat) naming the file/field for malformed calibration files;
//   Error(kInvalidArgument) when a calibration belongs to another device (serial or geometry hash).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "appfab/camera/device_geometry.h"
#include "appfab/capture/hdr.h"
#include "appfab/optics/fit_range.h"

namespace appfab::calibration {

struct RegionMean {
  double mean = 0;   // DN/s
  double sigma = 0;  // standard error of the mean from the per-pixel noise model, DN/s
  std::size_t pixels = 0;
};

// Mean rate over `roi`; Error(kNumerical) naming `region` when a pixel is clipped in every exposure.
RegionMean region_mean(const capture::HdrImage& hdr, const camera::Roi& roi, const std::string& region);

struct CalibrationBand {
  double centre_nm = 0;
  double target_reflectance = 0;  // ρ_c(0°, 45°) reported for the gray target, (0, 1]
  double gray_rate_dn_per_s = 0;  // L_c (eq. 3.5)
  double gray_rate_sigma = 0;
  std::array<double, 4> patch_rate_dn_per_s{};  // P_c,i
};

struct Calibration {
  std::string id;           // content hash, 16 hex digits
  std::string created_utc;  // ISO 8601
  std::string device_serial;
  std::string geometry_hash;  // DeviceGeometry::hash() of the device it was made on
  std::string target_name;
  std::string session;  // the session folder it came from (informational)
  std::vector<CalibrationBand> bands;
  nlohmann::json provenance = nlohmann::json::object();

  void validate(const std::string& where = "calibration") const;  // Error(kFormat)
  // Error(kInvalidArgument) when this calibration was made on another device or geometry, or when
  // its band centres differ from the geometry's (check_band_centres, core/bands.h).
  void check_device(const std::string& device_serial, const camera::DeviceGeometry& geometry) const;
  std::string compute_id() const;
};

nlohmann::json to_json(const Calibration& c);
Calibration calibration_from_json(const nlohmann::json& j, const std::string& where);
Calibration read_calibration(const std::string& path);
void write_calibration(const std::string& path, const Calibration& c);  // atomic; fills nothing in

// Per-band gray-target HDR images (reflectance LED of band b on) → a Calibration (eq. 3.5).
Calibration calibrate_gray_target(const std::vector<capture::HdrImage>& reflectance_hdr,
                                  const camera::DeviceGeometry& geometry,
                                  const std::vector<double>& target_reflectance,
                                  const std::string& device_serial);

// s = mean_i P_i / P_c,i. Error(kNumerical) naming the patch when a rate is not > 0.
double drift_ratio(const std::array<double, 4>& run_patch_rate, const std::array<double, 4>& cal_patch_rate);

// F_t(0°)·F_t(45°) from air into a medium of relative index eta (unpolarised Fresnel).
double fresnel_product(double eta, double illumination_deg = 45.0);

// eq. 3.6 with the drift ratio: ρ̄ = ρ_c / ft_product · L_s / (drift · L_c).
double rho_bar(double sample_rate, double gray_rate, double target_reflectance, double drift,
               double ft_product);

struct Profile {
  std::vector<double> r_mm, value, sigma;
};

// The scan line of `band`'s fibre from x_start_px to x_end_px, scaled by 1/scale.
// Error(kNumerical) when a scan-line pixel is clipped in every exposure.
Profile extract_profile(const capture::HdrImage& hdr, const camera::DeviceGeometry& geometry, int band,
                        double scale);

struct FitRangeOptions {
  optics::FitRangeOptions rule;                      // optics/fit_range.h
  std::optional<std::array<double, 2>> override_mm;  // manual [r0, r1]
  void validate() const;
};

// found, range_mm, source ("auto", "override", or why none was found), slope_per_mm, ...
using FitRange = optics::FitRange;

FitRange find_fit_range(const Profile& profile, const FitRangeOptions& options);

}  // namespace appfab::calibration
