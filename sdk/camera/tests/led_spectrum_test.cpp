// LED spectra in the device geometry and the band response over wavelength (camera/led_spectrum.h,
// camera/device_geometry.h).
#include "appfab/camera/led_spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "appfab/camera/device_geometry.h"
#include "appfab/core/error.h"

#include "error_of.h"

namespace appfab::camera {
namespace {

using appfab::testing::error_of;

std::vector<double> grid(double lo, double hi, double step) {
  std::vector<double> g;
  for (double x = lo; x <= hi + 1e-9; x += step) g.push_back(x);
  return g;
}

TEST(LedSpectrum, TheReferenceBenchHasANominalGaussianPerBandCentredOnIt) {
  const DeviceGeometry g = default_device_geometry();
  ASSERT_EQ(g.leds.size(), 5u);
  for (int b = 0; b < 5; ++b) {
    const LedSpectrum& led = g.leds[static_cast<std::size_t>(b)];
    EXPECT_EQ(led.model, "gaussian");
    EXPECT_EQ(led.source, "nominal");
    EXPECT_NEAR(led.centroid_nm(), g.band_centres_nm[static_cast<std::size_t>(b)], 1e-9);
    // Half maximum at peak ± FWHM/2 (the definition of the width).
    EXPECT_NEAR(led.relative_power_at(led.peak_nm + led.fwhm_nm / 2), 0.5, 1e-12);
    EXPECT_NEAR(led.relative_power_at(led.peak_nm - led.fwhm_nm / 2), 0.5, 1e-12);
  }
}

// A triangle's centroid is the mean of its corners: (530 + 545 + 575) / 3 = 550 nm, though its peak
// is at 545 nm; its half maximum lies at 537.5 and 560 nm (FWHM 22.5 nm).
TEST(LedSpectrum, TableCentroidAndWidthOfAnAsymmetricTriangle) {
  LedSpectrum t;
  t.model = "table";
  t.wavelength_nm = {530, 545, 575};
  t.relative_power = {0, 1, 0};
  t.validate("t", "");
  EXPECT_NEAR(t.centroid_nm(), 550.0, 1e-6);
  EXPECT_NEAR(t.fwhm_estimate_nm(), 22.5, 1e-12);
  EXPECT_DOUBLE_EQ(t.relative_power_at(560), 0.5);
  EXPECT_EQ(t.relative_power_at(600), 0.0);
}

TEST(LedSpectrum, BandQuadratureSumsToOneAndReadsTheCentroidOfALinearFunctionAcrossAKnot) {
  LedSpectrum led;
  led.peak_nm = 500;
  led.fwhm_nm = 25;
  const BandQuadrature q = band_quadrature(led, {503.7});
  double w = 0, m = 0;
  for (std::size_t i = 0; i < q.weights.size(); ++i) {
    w += q.weights[i];
    m += q.weights[i] * q.nodes_nm[i];
  }
  EXPECT_NEAR(w, 1.0, 1e-14);
  EXPECT_NEAR(m, 500.0, 1e-4);  // composite Simpson, 2.5 nm panels
  EXPECT_NE(std::find(q.nodes_nm.begin(), q.nodes_nm.end(), 503.7), q.nodes_nm.end());  // the knot is a node
}

// H over the colour grid: rows sum to 1 (a flat reflectance reads the same in every band) and a
// linear reflectance x(λ) = λ reads the LED's centroid.
TEST(BandResponse, RowsSumToOneAndReadTheCentroidOfALinearSpectrum) {
  const DeviceGeometry g = default_device_geometry();
  const auto grid_nm = grid(400, 700, 5);
  const BandResponse h = band_response(g, grid_nm);
  ASSERT_EQ(h.weights.size(), 5u);
  for (int b = 0; b < 5; ++b) {
    const auto& row = h.weights[static_cast<std::size_t>(b)];
    ASSERT_EQ(row.size(), grid_nm.size());
    EXPECT_NEAR(std::accumulate(row.begin(), row.end(), 0.0), 1.0, 1e-14);
    double centroid = 0;
    for (std::size_t j = 0; j < row.size(); ++j) {
      EXPECT_GE(row[j], 0.0);
      centroid += row[j] * grid_nm[j];
    }
    EXPECT_NEAR(centroid, g.band_centres_nm[static_cast<std::size_t>(b)], 0.01) << "band " << b;
  }
}

TEST(BandResponse, GridsThatMissAnLedOrAreTooCoarseAreRefusedNamingTheBand) {
  const DeviceGeometry g = default_device_geometry();
  const std::string outside = error_of([&] { band_response(g, grid(450, 700, 5)); });
  EXPECT_NE(outside.find("band 0 (450 nm)"), std::string::npos) << outside;
  EXPECT_NE(outside.find("outside the grid 450..700 nm"), std::string::npos) << outside;
  const std::string coarse = error_of([&] { band_response(g, grid(380, 720, 20)); });
  EXPECT_NE(coarse.find("coarser than half the FWHM"), std::string::npos) << coarse;
  EXPECT_NE(error_of([&] {
              band_response(g, {400, 500, 450});
            }).find("wavelengths_nm[2]"),
            std::string::npos);
  DeviceGeometry none = g;
  none.leds.clear();
  EXPECT_NE(error_of([&] { band_response(none, grid(400, 700, 5)); }).find("no LED spectra"),
            std::string::npos);
}

// Files written before LED spectra existed read as before, and their hash is unchanged by the
// spectra (a calibration made on the device stays valid: eq. 3.5 divides by a flat gray target).
TEST(DeviceGeometryLeds, FilesWithoutLedsStillReadAndTheHashIgnoresTheSpectra) {
  nlohmann::json j = to_json(default_device_geometry());
  ASSERT_TRUE(j.contains("leds"));
  const DeviceGeometry with = device_geometry_from_json(j, "with.json");
  j.erase("leds");
  const DeviceGeometry without = device_geometry_from_json(j, "without.json");
  EXPECT_TRUE(without.leds.empty());
  EXPECT_EQ(with.hash(), without.hash());
  EXPECT_FALSE(to_json(without).contains("leds"));
  EXPECT_EQ(device_geometry_from_json(to_json(with), "back").leds.size(), 5u);
}

TEST(DeviceGeometryLeds, ALedFarFromItsBandCentreIsAnErrorNamingIt) {
  nlohmann::json j = to_json(default_device_geometry());
  j["leds"][2]["peak_nm"] = 575;
  const std::string e = error_of([&] { device_geometry_from_json(j, "g.json"); });
  EXPECT_NE(e.find("'g.json': leds[2]: "), std::string::npos) << e;
  EXPECT_NE(e.find("centroid 575.0 nm is 25.0 nm from band 2's centre 550 nm (limit 10 nm)"),
            std::string::npos)
      << e;
  j["leds"][2]["peak_nm"] = 559;  // within the limit
  EXPECT_NO_THROW(device_geometry_from_json(j, "g.json"));
}

TEST(DeviceGeometryLeds, MalformedSpectraAreNamedWithTheirField) {
  const nlohmann::json good = to_json(default_device_geometry());
  auto expect_field = [&](nlohmann::json j, const std::string& field) {
    const std::string e = error_of([&] { device_geometry_from_json(j, "g.json"); });
    EXPECT_NE(e.find("'g.json': " + field + ": "), std::string::npos) << e;
  };
  auto j = good;
  j["leds"][1] = {
      {"band", 1}, {"model", "table"}, {"wavelength_nm", {480, 500, 490}}, {"relative_power", {0, 1, 0}}};
  expect_field(j, "leds[1].wavelength_nm[2]");
  j["leds"][1]["wavelength_nm"] = {480, 500, 520};
  j["leds"][1]["relative_power"] = {0, -1, 0};
  expect_field(j, "leds[1].relative_power[1]");
  j["leds"][1]["relative_power"] = {0, 0, 0};
  expect_field(j, "leds[1].relative_power");
  j["leds"][1]["relative_power"] = {0, 1};
  expect_field(j, "leds[1].relative_power");
  j = good;
  j["leds"][3]["fwhm_nm"] = nullptr;  // NaN as written by a JSON library
  expect_field(j, "leds[3].fwhm_nm");
  j = good;
  j["leds"][3]["model"] = "lorentzian";
  expect_field(j, "leds[3].model");
  j = good;
  j["leds"][3]["band"] = 4;
  expect_field(j, "leds[3].band");
  j = good;
  j["leds"].erase(4);
  expect_field(j, "leds");
}

}  // namespace
}  // namespace appfab::camera
