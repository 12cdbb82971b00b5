#include "appfab/calibration/calibration.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"

#include "error_of.h"
#include "json_reader_cases.h"
#include "temp_dir.h"

namespace appfab::calibration {
namespace {

using camera::DeviceGeometry;
using capture::HdrImage;

using appfab::testing::error_of;

HdrImage hdr_from(const DeviceGeometry& g, const std::function<double(int, int)>& rate,
                  double rel_sigma = 0.01) {
  HdrImage h;
  h.rate_dn_per_s = ImageF(g.width_px, g.height_px, 1);
  h.sigma_dn_per_s = ImageF(g.width_px, g.height_px, 1);
  h.valid = Image8(g.width_px, g.height_px, 1, 1);
  for (int y = 0; y < g.height_px; ++y) {
    for (int x = 0; x < g.width_px; ++x) {
      h.rate_dn_per_s.at(x, y) = static_cast<float>(rate(x, y));
      h.sigma_dn_per_s.at(x, y) = static_cast<float>(rel_sigma * std::abs(rate(x, y)) + 1e-3);
    }
  }
  return h;
}

bool in(const camera::Roi& r, int x, int y) {
  return x >= r.x && x < r.x + r.width && y >= r.y && y < r.y + r.height;
}

// A reflectance image: the sample (or target) of reflectance `rho_seen` everywhere, patches of their own.
HdrImage reflectance_image(const DeviceGeometry& g, double k, double drift, double rho_seen) {
  return hdr_from(g, [&](int x, int y) {
    for (const auto& p : g.patches) {
      if (in(p.roi, x, y)) return k * drift * p.reflectance;
    }
    return k * drift * rho_seen;
  });
}

TEST(Fresnel, ProductMatchesTabulatedGlassValues) {
  // n = 1.5: normal incidence R = 0.04; at 45°, Rs = 0.0920 and Rp = 0.0085 (Hecht, Optics, Fig. 4.49).
  EXPECT_NEAR(fresnel_product(1.5, 0.0), 0.96 * 0.96, 1e-9);
  EXPECT_NEAR(fresnel_product(1.5, 45.0), 0.96 * (1 - 0.5 * (0.0920 + 0.0085)), 2e-4);
  EXPECT_THROW(fresnel_product(0.9), Error);
}

TEST(Eq36, RhoBarFromRadiancesAndDrift) {
  // ρ̄ = ρ_c/(F F) · L_s/(s L_c) = 0.5/0.8 · 1000/(1.25 · 2000).
  EXPECT_NEAR(rho_bar(1000, 2000, 0.5, 1.25, 0.8), 0.25, 1e-15);
  EXPECT_NEAR(drift_ratio({2, 4, 6, 8}, {1, 2, 3, 4}), 2.0, 1e-15);
  EXPECT_NEAR(drift_ratio({1, 2, 3, 4}, {1, 1, 1, 1}), 2.5, 1e-15);
  EXPECT_NE(error_of([] { drift_ratio({1, 0, 1, 1}, {1, 1, 1, 1}); }).find("patch 1"), std::string::npos);
  EXPECT_THROW(rho_bar(1, 0, 0.5, 1, 0.9), Error);
}

TEST(Calibration, GrayTargetThenSampleRecoversTheReflectanceAndCancelsDrift) {
  const DeviceGeometry g = camera::default_device_geometry();
  const double k = 2e5, rho_c = 0.5, eta = 1.41;
  const double ft = fresnel_product(eta);
  std::vector<HdrImage> gray;
  for (int b = 0; b < g.band_count(); ++b)
    gray.push_back(reflectance_image(g, k * (1 + 0.1 * b), 1.0, rho_c));
  const Calibration cal = calibrate_gray_target(gray, g, std::vector<double>(5, rho_c), "SIM-0001");
  EXPECT_EQ(cal.id, cal.compute_id());
  for (int b = 0; b < g.band_count(); ++b) {
    const double rho_true = 0.1 + 0.15 * b;
    const double drift = 0.8 + 0.1 * b;
    const HdrImage run = reflectance_image(g, k * (1 + 0.1 * b), drift, ft * rho_true);  // eq. 3.4
    std::array<double, 4> patches{};
    for (int i = 0; i < 4; ++i) patches[i] = region_mean(run, g.patches[i].roi, "p").mean;
    const double s = drift_ratio(patches, cal.bands[b].patch_rate_dn_per_s);
    EXPECT_NEAR(s, drift, 1e-6);
    const double ls = region_mean(run, g.reflectance_roi, "roi").mean;
    EXPECT_NEAR(rho_bar(ls, cal.bands[b].gray_rate_dn_per_s, rho_c, s, ft), rho_true, 1e-6 * rho_true);
    // Ignoring the patches leaves the drift in ρ̄.
    EXPECT_NEAR(rho_bar(ls, cal.bands[b].gray_rate_dn_per_s, rho_c, 1.0, ft), rho_true * drift, 1e-6);
  }
}

TEST(Calibration, RegionMeanRefusesSaturatedPatch) {
  const DeviceGeometry g = camera::default_device_geometry();
  HdrImage h = reflectance_image(g, 1e5, 1, 0.5);
  h.valid.at(g.patches[2].roi.x + 3, g.patches[2].roi.y + 4) = 0;
  const RegionMean m = region_mean(h, g.patches[0].roi, "patch D1");
  EXPECT_NEAR(m.mean, 1e5 * 0.8, 1e-2);
  EXPECT_NEAR(m.sigma, 0.01 * 1e5 * 0.8 / 40, 1e-2);  // σ/√N for N = 1600 equal pixels
  std::vector<HdrImage> gray(5, h);
  const std::string e = error_of([&] { calibrate_gray_target(gray, g, std::vector<double>(5, 0.5), "X"); });
  EXPECT_NE(e.find("patch D3: 1 pixel(s) clipped in every exposure"), std::string::npos) << e;
}

// The calibration of device SIM-0001 from a uniform gray target of reflectance 0.5 in every band.
Calibration half_gray_calibration(const DeviceGeometry& g) {
  std::vector<HdrImage> gray(5, reflectance_image(g, 1e5, 1, 0.5));
  return calibrate_gray_target(gray, g, std::vector<double>(5, 0.5), "SIM-0001");
}

TEST(Calibration, FileRoundTripsAndRejectsEditsNaNAndOtherDevices) {
  const DeviceGeometry g = camera::default_device_geometry();
  const Calibration cal = half_gray_calibration(g);
  const appfab::testing::TempDir tmp("appfab_cal");
  const auto& dir = tmp.path;
  const std::string path = (dir / "cal.json").string();
  write_calibration(path, cal);
  const Calibration back = read_calibration(path);
  EXPECT_EQ(back.id, cal.id);
  EXPECT_DOUBLE_EQ(back.bands[3].patch_rate_dn_per_s[2], cal.bands[3].patch_rate_dn_per_s[2]);
  EXPECT_NO_THROW(back.check_device("SIM-0001", g));
  EXPECT_NE(error_of([&] { back.check_device("SIM-0002", g); }).find("made on device 'SIM-0001'"),
            std::string::npos);
  DeviceGeometry other = g;
  other.profile_x_start_px += 2;
  EXPECT_NE(error_of([&] { back.check_device("SIM-0001", other); }).find("device geometry"),
            std::string::npos);

  auto j = to_json(cal);
  j["bands"][1]["gray_rate_dn_per_s"] = nullptr;  // what nlohmann writes for NaN
  write_file_atomic(path, j.dump());
  EXPECT_NE(error_of([&] {
              read_calibration(path);
            }).find("bands[1].gray_rate_dn_per_s: must be a finite number, got null"),
            std::string::npos);
  j = to_json(cal);
  j["bands"][0]["target_reflectance"] = 0.6;
  write_file_atomic(path, j.dump());
  EXPECT_NE(error_of([&] { read_calibration(path); }).find("'" + path + "': id: does not match the content"),
            std::string::npos);
  write_file_atomic(path, to_json(cal).dump().substr(0, 100));
  EXPECT_NE(error_of([&] { read_calibration(path); }).find("not valid JSON"), std::string::npos);
}

TEST(Profile, ScanLineIsMeasuredFromTheFibreCentre) {
  const DeviceGeometry g = camera::default_device_geometry();
  const double k = 3e6, ratio = g.power_ratio_mm2[1];
  auto R = [](double r) { return 0.2 * std::exp(-1.5 * r) / r; };
  const double cx = g.fibre_centre_x_mm();
  const double cy = (g.fibre_for_band(1).row_px + 0.5) * g.pixel_pitch_mm;
  const HdrImage h = hdr_from(g, [&](int x, int y) {
    const double dx = (x + 0.5) * g.pixel_pitch_mm - cx, dy = (y + 0.5) * g.pixel_pitch_mm - cy;
    return k * ratio * R(std::hypot(dx, dy));
  });
  const Profile p = extract_profile(h, g, 1, k * ratio);
  ASSERT_EQ(p.r_mm.size(), static_cast<std::size_t>(g.profile_x_end_px - g.profile_x_start_px));
  EXPECT_NEAR(p.r_mm.front(), 0.9 + 0.025, 1e-12);
  for (std::size_t i = 0; i < p.r_mm.size(); i += 37)
    EXPECT_NEAR(p.value[i], R(p.r_mm[i]), 1e-6 * R(p.r_mm[i]));
  EXPECT_THROW(extract_profile(h, g, 9, 1.0), Error);
}

TEST(FitRange, ShrinksToTheStraightPartOfLogRR) {
  // log(r R) straight for r >> 1 (eq. 3.8); a near-field excess log(1 + 2 e^{-r/0.6}) (0.36 at the
  // first sample, 0.1 at 1.9 mm) and a noise floor (sigma constant) that takes over near r = 6.7 mm.
  Profile p;
  const double floor = 1e-6;
  for (double r = 0.925; r < 20; r += 0.05) {
    const double v = 0.1 * std::exp(-1.2 * r) / r * (1 + 2.0 * std::exp(-r / 0.6));
    p.r_mm.push_back(r);
    p.value.push_back(v);
    p.sigma.push_back(0.002 * v + floor);
  }
  FitRangeOptions o;  // the shared rule (optics/fit_range.h) with its defaults
  const FitRange fr = find_fit_range(p, o);
  ASSERT_TRUE(fr.found) << fr.source;
  EXPECT_EQ(fr.source, "auto");
  // The ends of the window lie within max_end_deviation = 2 allowances (≈ 2 × tolerance 0.08 here,
  // sigma_log 0.002) of the line, and its RMS within one: the samples whose excess exceeds 0.3
  // (~4 allowances; r < 0.6 ln(2 / (e^0.3 − 1)) = 1.046 mm) are dropped.
  EXPECT_GT(fr.range_mm[0], 1.046);
  EXPECT_LT(fr.range_mm[0], 2.5);
  EXPECT_LE(fr.rms, 1.0);
  EXPECT_LE(fr.max_residual, 2 * 0.0801);
  // Usable while value > 5 sigma: 0.1 e^{-1.2 r}/r · 0.99 > 5e-6 ⇒ r < 6.7 mm; the noisy tail
  // (sigma_log up to 0.2) is kept, its scatter being explained by the noise.
  EXPECT_LT(fr.range_mm[1], 6.75);
  EXPECT_GT(fr.range_mm[1], 6.0);
  EXPECT_NEAR(fr.slope_per_mm, -1.2, 0.05);
  o.override_mm = std::array<double, 2>{2.0, 5.0};
  const FitRange ov = find_fit_range(p, o);
  EXPECT_EQ(ov.source, "override");
  EXPECT_EQ(ov.range_mm[1], 5.0);
  // A profile that is noise from the start has no range, and says why.
  Profile noise = p;
  for (auto& s : noise.sigma) s = 1.0;
  const FitRange none = find_fit_range(noise, FitRangeOptions{});
  EXPECT_FALSE(none.found);
  EXPECT_NE(none.source.find("above the noise"), std::string::npos);
  o.override_mm = std::array<double, 2>{5.0, 2.0};
  EXPECT_THROW(find_fit_range(p, o), Error);
}

// The reader's messages name the file and the field (appfab/io/json_fields.h); a number out of its
// range is named too.
TEST(Calibration, ReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  const DeviceGeometry g = camera::default_device_geometry();
  std::vector<HdrImage> gray(5, reflectance_image(g, 1e5, 1, 0.5));
  const Calibration cal = calibrate_gray_target(gray, g, std::vector<double>(5, 0.5), "SIM-0001");
  const appfab::testing::TempDir dir("calibration_reader");
  appfab::testing::expect_reader_errors({dir / "cal.json", to_json(cal), "appfab.calibration", 1,
                                         "/device/serial", "/bands/2/patch_rate_dn_per_s/3"},
                                        [](const std::string& p) { read_calibration(p); });
  auto j = to_json(cal);
  j["bands"][4]["target_reflectance"] = 1.5;
  EXPECT_EQ(error_of([&] { calibration_from_json(j, "cal.json"); }),
            "'cal.json': bands[4].target_reflectance: must be in (0, 1]");
}

// A complete calibration whose free "provenance" nests 100,000 deep: the reader used to build the
// DOM, then hash it (compute_id dumps recursively) and overflow the stack. Now the depth is counted
// over the text first and the file is refused by name.
TEST(Calibration, DeeplyNestedProvenanceIsRefusedBeforeHashing) {
  const DeviceGeometry g = camera::default_device_geometry();
  const Calibration cal = half_gray_calibration(g);
  const appfab::testing::TempDir tmp("appfab_cal_deep");
  const auto& dir = tmp.path;
  const std::string path = (dir / "cal.json").string();
  auto j = to_json(cal);
  j["provenance"] = "DEEP";
  std::string text = j.dump();
  text.replace(text.find("\"DEEP\""), 6, std::string(100000, '[') + std::string(100000, ']'));
  write_file_atomic(path, text);
  const std::string e = error_of([&] { read_calibration(path); });
  EXPECT_NE(e.find("'" + path + "': JSON nests deeper than the limit of 64"), std::string::npos) << e;
}

// A calibration whose band 0 sits at 999 nm (id recomputed, so the file is self-consistent) must
// not be applied to the device's 450 nm band: the centres are compared where the two meet.
TEST(Calibration, BandCentresMustMatchTheDeviceGeometry) {
  const DeviceGeometry g = camera::default_device_geometry();
  Calibration cal = half_gray_calibration(g);
  ASSERT_DOUBLE_EQ(g.band_centres_nm[0], 450.0);
  cal.bands[0].centre_nm = 450.4;  // within 0.5 nm: rounding in a hand-written file
  cal.id = cal.compute_id();
  EXPECT_NO_THROW(cal.check_device("SIM-0001", g));
  cal.bands[0].centre_nm = 999.0;
  cal.id = cal.compute_id();
  const std::string e = error_of([&] { cal.check_device("SIM-0001", g); });
  EXPECT_NE(e.find("band 0: 999 nm in calibration " + cal.id + " but 450 nm in device geometry"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace appfab::calibration
