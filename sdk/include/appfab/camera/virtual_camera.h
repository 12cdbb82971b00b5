// VirtualBenchCamera — renders what the measurement camera would see for a virtual sample with
// known optics, so that a simulated instrument run has ground truth (spec §3.4; docs/capture_validation.md).
//
// Contract
//   The image follows the device geometry (camera/device_geometry.h) and the LED state at the
//   time of each exposure (led_source(t_ns), e.g. the sim firmware's LED state, or VirtualLeds).
//   Rates in DN/s, for band b at drive u and LED drift s_b (this run's LED intensity relative to
//   nominal):
//   - reflectance LED b: every sample pixel shows u·s_b·K_b·observed_reflectance_b (eq. 3.4:
//     for a sample observed_reflectance = F_t(0°)F_t(45°)ρ, for the gray target ρ_c), the four
//     patches u·s_b·K_b·patch reflectance; K_b = white_rate_dn_per_s[b] is the rate of an ideal
//     white Lambertian reflector at full drive.
//   - profile LED b: pixels right of the housing edge (x >= x_start_px) show
//     u·s_b·K_b·power_ratio_mm2[b]·R_b(r), r the distance (mm) from the pixel centre to the centre
//     of band b's fibre; the patches and the housing are dark. R_b is tabulated once on a
//     pitch/8 grid (log-linear interpolation); rendered_profile() returns exactly what was rendered.
//   - the sensor adds its black level (geometry black_level_dn) + dark_current_dn_per_s·t, shot noise
//   (electrons_per_dn), read noise
//     (read_noise_dn), rounds to integers and clips to [0, 2^bit_depth − 1] (12-bit by default).
//   Noise depends only on (seed, frame sequence number). Timestamps come from a virtual
//   CLOCK_MONOTONIC that starts at start_time_ns and advances by exposure + readout_us per frame.
//   Trigger modes: kSoftware (software_trigger) and kExternal (external_trigger(t_ns), called by
//   the sim firmware's trigger line).
//   Errors: Error(kInvalidArgument) for options/scene sizes that do not match the geometry's bands,
//   a non-positive exposure or gain; Error(kTimeout) from wait_frame when no frame was triggered.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <vector>

#include "appfab/camera/camera.h"
#include "appfab/camera/device_geometry.h"

namespace appfab::camera {

using LedStateSource = std::function<LedState(std::int64_t t_ns)>;

struct VirtualScene {
  std::string name = "virtual sample";
  bool gray_target = false;                  // true: a Lambertian gray target, no profile light
  std::vector<double> observed_reflectance;  // per band, see above
  std::vector<std::function<double(double r_mm)>> profile;  // per band R_d(r) in 1/mm² (samples)
  void validate(int bands) const;
};

struct VirtualCameraOptions {
  std::vector<double> white_rate_dn_per_s;  // K_b per band (> 0)
  std::vector<double> led_drift;            // s_b per band (> 0; 1 = nominal)
  double dark_current_dn_per_s = 2;
  bool noise = true;
  std::uint64_t seed = 1;
  std::int64_t start_time_ns = 1'000'000'000;
  double readout_us = 50'000;
  std::string serial = "VBENCH-0001";
  void validate(int bands) const;
};

// Per-band LED drift factors 1 + amplitude·u, u uniform in [−1, 1], from `seed` (between runs).
std::vector<double> random_led_drift(int bands, double amplitude, std::uint64_t seed);

class VirtualBenchCamera : public Camera {
 public:
  VirtualBenchCamera(DeviceGeometry geometry, VirtualScene scene, VirtualCameraOptions options,
                     LedStateSource led_source);
  CameraInfo info() const override;
  void set_exposure_us(double exposure_us) override;
  void set_gain(double gain) override;
  void set_trigger_mode(TriggerMode mode) override;
  void start() override;
  void stop() override;
  void software_trigger() override;
  Frame wait_frame(int timeout_ms) override;

  void external_trigger(std::int64_t t_ns);  // kExternal: start an exposure at t_ns
  std::int64_t now_ns() const { return clock_ns_; }
  // Ground truth: the R_b(r) and observed reflectance actually rendered.
  double rendered_profile(int band, double r_mm) const;
  double observed_reflectance(int band) const { return scene_.observed_reflectance.at(band); }
  // Noise-free rate (DN/s) at pixel (x, y) for an LED state.
  double expected_rate(const LedState& led, int x, int y);

 private:
  const std::vector<float>& rate_image(int set, int channel);
  Frame render(std::int64_t t_ns);

  DeviceGeometry geometry_;
  VirtualScene scene_;
  VirtualCameraOptions options_;
  LedStateSource led_source_;
  double exposure_us_ = 10'000, gain_ = 1;
  TriggerMode mode_ = TriggerMode::kSoftware;
  bool started_ = false;
  std::int64_t clock_ns_;
  std::uint64_t sequence_ = 0;
  std::deque<std::int64_t> pending_;
  std::vector<std::vector<double>> table_;  // per band R on the r grid
  double table_r0_ = 0, table_dr_ = 0;
  std::map<std::pair<int, int>, std::vector<float>> rates_;
};

}  // namespace appfab::camera
