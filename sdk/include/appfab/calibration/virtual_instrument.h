// The virtual instrument: the sim firmware + the virtual bench camera + capture sessions +
// calibration, with ground truth (spec §3.4; docs/capture_validation.md). `appfab measure --virtual` runs it.
//
// Contract
//   A VirtualSample ("format": "appfab.virtual_sample", docs/formats.md) gives, per band, the
//   reduced albedo in (0, 1) and reduced extinction sigma_t_per_mm > 0 of a homogeneous sample of
//   index eta, and the model that renders it:
//     "qd": profile R(r) = optics::qd_disk_profile (eq. 3.1 under the 1 mm fibre as a uniformly lit
//           disk of radius geometry.fibre_diameter_mm / 2, as "mc"; tabulated every 0.01 mm),
//           ρ from optics::RhoTable::for_eta(eta) (eq. 3.2) at optical thickness σ_t·d unless "rho" is given;
//     "mc": profile from optics::run_mc with the 1 mm fibre as a disk source (radius 0.5 mm; 0.2 mm
//           annuli, log-linear interpolation), ρ from
//           a kInside run normalised as the ρ table is (R_esc / (1 − 2C1(1/η)), optics/rho_table.h)
//           unless "rho" is given.
//   A spectral virtual sample gives, instead of "bands", a "spectrum": strictly increasing
//   wavelength_nm (> 0) with, at each, albedo in (0, 1) and sigma_t_per_mm > 0 (or, instead of
//   those two, sigma_a_per_mm >= 0 and reduced sigma_s_per_mm > 0, with albedo = σs'/(σs'+σa) and
//   σt' = σs'+σa), and optionally rho in [0, 2) (a reflectance spectrum replacing the model's ρ);
//   linear between the points. Each band b is then rendered as a real instrument with the
//   geometry's LEDs would see it: the observed reflectance and the profile are the means of the
//   monochromatic ones weighted by LED b's spectrum, Σ_j w_bj X(λ_j) (camera/led_spectrum.h
//   band_quadrature, the sample's knots included), so a spectrally flat sample renders exactly as
//   the per-band sample with the same numbers, and a steep edge inside a band gives the LED-
//   weighted value, not the centre wavelength's. The spectrum must cover each LED's support
//   (Error(kInvalidArgument) naming the band and both ranges) and the geometry must have LED
//   spectra. ("mc": one Monte Carlo run per node, seeds mc_seed + 1000·b + j.)
//   run_virtual_instrument performs, in options.work_dir, a gray-target calibration run (target
//   reflectance options.gray_reflectance; program id 1: one reflectance step per band) and a sample
//   run (program id 2: the standard plan's reflectance and profile steps), each with its own LED
//   drift (random_led_drift, amplitude options.drift_amplitude, seeds derived from options.seed),
//   calibrates, and measures. Each run is a firmware capture (capture/firmware_capture.h): the plan
//   becomes an appfab.program (program_from_plan, stored as <session>/program.json) that runs on
//   the instrument at options.device_uri ("sim": a fresh appfab_fw_sim at options.sim_speed) and
//   the camera renders every EXPOSURE event with the LED state the firmware reports; the sessions
//   are ordinary capture sessions (events.jsonl holds the firmware's events). The result carries
//   the truth: the rendered ρ and the rendered profile at the measured radii.
//   Errors: Error(kFormat) naming the file and field for malformed sample files (NaN included);
//   Error(kInvalidArgument) for out-of-range options or a band count that differs from the geometry.
#pragma once

#include <string>
#include <vector>

#include "appfab/calibration/pipeline.h"
#include "appfab/camera/device_geometry.h"
#include "appfab/camera/virtual_camera.h"

namespace appfab::calibration {

struct VirtualSampleBand {
  double centre_nm = 0;
  double albedo = 0.99;
  double sigma_t_per_mm = 10;
  double rho = -1;  // < 0: from the model
};

struct VirtualSampleSpectrum {
  std::vector<double> wavelength_nm, albedo, sigma_t_per_mm;
  std::vector<double> rho;  // empty: from the model
  // Linear interpolation at lambda_nm (inside [front, back]).
  double albedo_at(double lambda_nm) const;
  double sigma_t_at(double lambda_nm) const;
  double rho_at(double lambda_nm) const;  // < 0 when rho is empty
};

struct VirtualSample {
  std::string name = "virtual sample";
  double eta = 1.41;
  std::string model = "qd";  // "qd" | "mc"
  std::uint64_t mc_photons = 200000;
  std::uint64_t mc_seed = 1;
  std::vector<VirtualSampleBand> bands;  // per-band sample (empty when spectral)
  VirtualSampleSpectrum spectrum;        // spectral sample (empty wavelength_nm when per band)
  bool spectral() const { return !spectrum.wavelength_nm.empty(); }
  void validate(const std::string& where = "virtual sample") const;
};

VirtualSample virtual_sample_from_json(const nlohmann::json& j, const std::string& where);
nlohmann::json to_json(const VirtualSample& s);
VirtualSample read_virtual_sample(const std::string& path);

// The scene the virtual camera renders for `sample` at `thickness_mm` (observed reflectance
// F_t(0°)F_t(45°)ρ, eq. 3.4, and the model's R(r)); rendered_rho receives ρ per band (for a
// spectral sample, the LED-weighted ρ of each of the geometry's bands).
camera::VirtualScene make_virtual_scene(const VirtualSample& sample, const camera::DeviceGeometry& geometry,
                                        double thickness_mm, std::vector<double>* rendered_rho = nullptr);

struct VirtualRunOptions {
  camera::DeviceGeometry geometry;
  double thickness_mm = 10;
  std::string work_dir;           // sessions go to <work_dir>/calibration and <work_dir>/sample
  double drift_amplitude = 0.05;  // LED drift between runs, fraction
  std::uint64_t seed = 1;
  double gray_reflectance = 0.5;     // ρ_c(0°, 45°) of the gray target, every band
  double white_rate_dn_per_s = 2e5;  // K of every band at full drive
  bool noise = true;
  std::string device_uri = "sim";  // the firmware that runs the programs (device/transport.h)
  double sim_speed = 100;          // sim: device time per real time (the sample run: ~24 s -> 0.24 s)
  std::vector<double> reflectance_exposures_us = {500, 2000, 8000, 32000};
  std::vector<double> profile_exposures_us = {1000, 8000, 64000, 512000, 4096000};
  MeasureOptions measure;  // thickness/eta/sample are filled in from the sample and options
  void validate() const;
};

struct VirtualRunResult {
  MeasureResult result;
  Calibration calibration;
  std::vector<double> rendered_rho;                   // ρ per band as rendered
  std::vector<std::vector<double>> rendered_profile;  // per band, at result.measurement.bands[b].r_mm
  std::vector<double> drift_calibration_run, drift_sample_run;
  std::string calibration_session, sample_session;
};

VirtualRunResult run_virtual_instrument(const VirtualSample& sample, const VirtualRunOptions& options);

}  // namespace appfab::calibration
