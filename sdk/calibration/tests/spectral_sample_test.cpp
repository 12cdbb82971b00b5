// Spectral virtual samples: each band rendered as the LED-spectrum-weighted result, as a real
// instrument with those LEDs sees it (calibration/virtual_instrument.h, camera/led_spectrum.h).
#include <gtest/gtest.h>

#include <cmath>

#include "../../camera/tests/half_geometry.h"
#include "appfab/calibration/virtual_instrument.h"
#include "appfab/core/error.h"

#include "error_of.h"
#include "temp_dir.h"

namespace appfab::calibration {
namespace {

using appfab::testing::error_of;

camera::DeviceGeometry geometry() { return camera::testing::half_resolution_geometry(); }

VirtualSample flat_spectral(double albedo, double sigma_t) {
  VirtualSample s;
  s.name = "flat";
  s.spectrum.wavelength_nm = {380, 720};
  s.spectrum.albedo = {albedo, albedo};
  s.spectrum.sigma_t_per_mm = {sigma_t, sigma_t};
  return s;
}

// A spectrally flat sample is every band's per-band sample: nothing changes.
TEST(SpectralSample, AFlatSpectrumRendersAsThePerBandSample) {
  const auto g = geometry();
  VirtualSample per_band;
  per_band.name = "flat";
  for (double nm : g.band_centres_nm) per_band.bands.push_back({nm, 0.995, 3.0, -1});
  std::vector<double> rho_band, rho_spectral;
  const auto a = make_virtual_scene(per_band, g, 20, &rho_band);
  const auto b = make_virtual_scene(flat_spectral(0.995, 3.0), g, 20, &rho_spectral);
  ASSERT_EQ(rho_spectral.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_NEAR(rho_spectral[k] / rho_band[k], 1.0, 1e-12) << "band " << k;
    EXPECT_NEAR(b.observed_reflectance[k] / a.observed_reflectance[k], 1.0, 1e-12);
    for (double r : {0.5, 0.95, 2.0, 7.5, 20.0}) {
      EXPECT_NEAR(b.profile[k](r) / a.profile[k](r), 1.0, 1e-12) << "band " << k << " r " << r;
    }
  }
}

// A reflectance edge: ρ = 0.2 below 540 nm and 0.8 above (a ramp 2 pm wide). The 550 nm LED is a
// Gaussian of 20 nm FWHM (σ = 20 / (2√(2 ln 2)) nm), so the fraction of its power above 540 nm is
// Φ(10 nm / σ) = Φ(√(2 ln 2)) = ½(1 + erf(√(ln 2))) = 0.88048, and band 2 reads
// 0.2 + 0.6 · 0.88048 = 0.72829 — not the 0.8 at its centre wavelength. Bands 0 and 1 lie wholly
// below the edge (0.2; band 1's LED support ends at 540 nm, where its power is 2⁻¹⁶ of the peak),
// bands 3 and 4 above (0.8).
TEST(SpectralSample, ASteepEdgeInsideABandGivesTheLedWeightedValueNotTheCentreValue) {
  const auto g = geometry();
  VirtualSample s;
  s.name = "edge";
  s.spectrum.wavelength_nm = {380, 539.999, 540.001, 720};
  s.spectrum.albedo = {0.99, 0.99, 0.99, 0.99};
  s.spectrum.sigma_t_per_mm = {3, 3, 3, 3};
  s.spectrum.rho = {0.2, 0.2, 0.8, 0.8};
  std::vector<double> rho;
  const auto scene = make_virtual_scene(s, g, 20, &rho);
  const double expected = 0.2 + 0.6 * 0.5 * (1 + std::erf(std::sqrt(std::log(2.0))));
  EXPECT_NEAR(expected, 0.72829, 1e-5);  // the hand value above
  EXPECT_NEAR(rho[2], expected, 1e-4);
  EXPECT_GT(s.spectrum.rho_at(550) - rho[2], 0.07);  // the centre wavelength would read 0.8
  EXPECT_NEAR(rho[0], 0.2, 1e-12);
  EXPECT_NEAR(rho[1], 0.2, 1e-9);
  EXPECT_NEAR(rho[3], 0.8, 1e-12);
  EXPECT_NEAR(rho[4], 0.8, 1e-12);
  const double ft = scene.observed_reflectance[0] / rho[0];  // F_t(0°)F_t(45°), eq. 3.4
  EXPECT_NEAR(scene.observed_reflectance[2], ft * rho[2], 1e-12);
}

TEST(SpectralSample, AbsorptionAndScatteringCurvesAndRoundTrip) {
  const nlohmann::json j = {{"format", "appfab.virtual_sample"},
                            {"version", 1},
                            {"name", "pigmented"},
                            {"spectrum",
                             {{"wavelength_nm", {400, 550, 700}},
                              {"sigma_a_per_mm", {0.5, 0.05, 0.01}},
                              {"sigma_s_per_mm", {4.5, 3.95, 2.99}}}}};
  const VirtualSample s = virtual_sample_from_json(j, "s.json");
  ASSERT_TRUE(s.spectral());
  EXPECT_DOUBLE_EQ(s.spectrum.sigma_t_per_mm[0], 5.0);
  EXPECT_DOUBLE_EQ(s.spectrum.albedo[0], 0.9);  // σs'/(σs' + σa)
  EXPECT_NEAR(s.spectrum.albedo_at(475), (0.9 + 3.95 / 4.0) / 2, 1e-15);
  const VirtualSample back = virtual_sample_from_json(to_json(s), "back");
  EXPECT_EQ(back.spectrum.albedo, s.spectrum.albedo);
  EXPECT_EQ(back.spectrum.sigma_t_per_mm, s.spectrum.sigma_t_per_mm);
  EXPECT_FALSE(to_json(s).contains("bands"));
  VirtualSample per_band;
  per_band.bands.push_back({450, 0.99, 3, -1});
  EXPECT_FALSE(to_json(per_band).contains("spectrum"));  // per-band files are written as before
}

TEST(SpectralSample, BadSpectraAndMissingLedsAreClearErrors) {
  const auto g = geometry();
  VirtualSample narrow = flat_spectral(0.99, 3);
  narrow.spectrum.wavelength_nm = {420, 720};
  const std::string e = error_of([&] { make_virtual_scene(narrow, g, 20); });
  EXPECT_NE(e.find("its spectrum (420..720 nm) does not cover band 0's LED (410..490 nm)"), std::string::npos)
      << e;
  auto no_leds = g;
  no_leds.leds.clear();
  EXPECT_NE(error_of([&] { make_virtual_scene(flat_spectral(0.99, 3), no_leds, 20); }).find("no LED spectra"),
            std::string::npos);
  nlohmann::json j = to_json(flat_spectral(0.99, 3));
  j["spectrum"]["wavelength_nm"] = {500, 450};
  EXPECT_NE(error_of([&] { virtual_sample_from_json(j, "s.json"); }).find("spectrum.wavelength_nm[1]"),
            std::string::npos);
  j = to_json(flat_spectral(0.99, 3));
  j["spectrum"]["albedo"] = {0.99, 1.5};
  EXPECT_NE(error_of([&] { virtual_sample_from_json(j, "s.json"); }).find("spectrum.albedo[1]"),
            std::string::npos);
  j = to_json(flat_spectral(0.99, 3));
  j["spectrum"]["sigma_t_per_mm"] = {3, nullptr};
  EXPECT_NE(error_of([&] { virtual_sample_from_json(j, "s.json"); }).find("spectrum.sigma_t_per_mm[1]"),
            std::string::npos);
  j = to_json(flat_spectral(0.99, 3));
  j["bands"] = nlohmann::json::array({{{"centre_nm", 450}, {"albedo", 0.9}, {"sigma_t_per_mm", 1}}});
  EXPECT_NE(error_of([&] { virtual_sample_from_json(j, "s.json"); }).find("not both"), std::string::npos);
}

// End to end: the virtual instrument measures what it rendered for a spectral sample too.
TEST(SpectralSample, TheVirtualInstrumentMeasuresTheLedWeightedRho) {
  appfab::testing::TempDir dir("spectral");
  VirtualSample s;
  s.name = "yellowish";
  s.spectrum.wavelength_nm = {380, 470, 520, 720};
  s.spectrum.albedo = {0.95, 0.95, 0.998, 0.998};
  s.spectrum.sigma_t_per_mm = {3, 3, 3, 3};
  VirtualRunOptions o;
  o.geometry = geometry();
  o.thickness_mm = 20;
  o.work_dir = dir.str();
  o.reflectance_exposures_us = {1000, 8000};
  o.profile_exposures_us = {2000, 64000, 2048000};
  const VirtualRunResult r = run_virtual_instrument(s, o);
  ASSERT_EQ(r.result.measurement.bands.size(), 5u);
  for (std::size_t b = 0; b < 5; ++b)
    EXPECT_NEAR(r.result.measurement.bands[b].rho / r.rendered_rho[b], 1.0, 0.005) << "band " << b;
  EXPECT_LT(r.rendered_rho[0], r.rendered_rho[1]);  // the absorption edge between 470 and 520 nm
  EXPECT_LT(r.rendered_rho[1], r.rendered_rho[2]);
}

}  // namespace
}  // namespace appfab::calibration
