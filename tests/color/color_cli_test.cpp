// `appfab color measurement | recipe | delta` end to end: known colours (a spectrally flat gray, the
// CIEDE2000 test pairs of Sharma, Wu and Dalal 2005), the library's colour of a recipe, pictures,
// the device file's LED spectra as band responses, and bad inputs (exit 1 / exit 2).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "appfab/camera/device_geometry.h"
#include "appfab/fit/forward.h"
#include "appfab/fit/pigments.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/measurement.h"
#include "appfab/io/png.h"
#include "appfab/recipe/color.h"
#include "appfab/recipe/recipe.h"
#include "run_command.h"
#include "temp_dir.h"

namespace appfab::testing {
namespace {

const std::string& appfab() {
  static const std::string path = bin_path("appfab");
  return path;
}

// A measurement with the given ρ per band (450..650 nm) and a short flat profile.
std::string write_measurement(const TempDir& dir, const std::string& name, const std::vector<double>& rho) {
  Measurement m;
  m.sample = name;
  m.thickness_mm = 20;
  for (std::size_t b = 0; b < rho.size(); ++b) {
    BandMeasurement bm;
    bm.centre_nm = 450.0 + 50.0 * static_cast<double>(b);
    bm.rho = rho[b];
    bm.rho_sigma = 1e-4;
    bm.r_mm = {1, 2, 3};
    bm.profile = {0.1, 0.05, 0.02};
    bm.profile_sigma = {0.001, 0.001, 0.001};
    m.bands.push_back(bm);
  }
  nlohmann::json j;
  to_json(j, m);
  const std::string path = dir / (name + ".json");
  write_file_atomic(path, j.dump());
  return path;
}

nlohmann::json json_of(const CommandResult& r) {
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

// ρ = 0.5 in every band is, seen from air, a spectrally flat reflectance R = s · 0.5 with
// s = F_t(0)(1 − 2C1(1/η)) (recipe/color.h); it has Y = 100 R under any illuminant, so
// L* = 116 · R^(1/3) − 16 and a* = b* = 0 (CIE 15:2004). Reconstructed from five bands with the
// Munsell basis it is flat to within what the basis spans: L* to 0.5, a*, b* to 1.5.
TEST(ColorCli, AFlatGrayMeasurementIsNeutralWithTheLightnessOfItsReflectance) {
  TempDir dir("color_cli");
  const std::string m = write_measurement(dir, "gray", {0.5, 0.5, 0.5, 0.5, 0.5});
  for (const std::string ill : {"D65", "A", "planck:4700"}) {
    const auto j = json_of(run_command({appfab(), "color", "measurement", m, "--illuminant", ill, "--json"}));
    EXPECT_EQ(j["illuminant"], ill);
    const double R = 0.5 * recipe::RecipeColorModel::reflectance_per_rho(1.41);
    EXPECT_NEAR(j["reflectance_per_rho"].get<double>(), R / 0.5, 1e-15);
    EXPECT_NEAR(j["lab"]["L"].get<double>(), 116 * std::cbrt(R) - 16, 0.5) << ill;
    EXPECT_LT(std::abs(j["lab"]["a"].get<double>()), 1.5) << ill;
    EXPECT_LT(std::abs(j["lab"]["b"].get<double>()), 1.5) << ill;
    EXPECT_NEAR(j["xyz"]["Y"].get<double>(), 100 * R, 2.0) << ill;
    EXPECT_FALSE(j["srgb"]["clipped"].get<bool>());
  }
}

// --out: the swatch is the reported sRGB colour; a saturated green is out of gamut, reported as such
// and drawn with a checkered border; the spectrum plot is an SVG.
TEST(ColorCli, SwatchAndSpectrumPlotShowTheColourAndItsClipping) {
  TempDir dir("color_cli");
  const std::string green = write_measurement(dir, "green", {0.02, 0.05, 0.9, 0.05, 0.02});
  const std::string out = dir / "out";
  const auto j = json_of(run_command({appfab(), "color", "measurement", green, "--out", out, "--json"}));
  EXPECT_TRUE(j["srgb"]["clipped"].get<bool>());
  EXPECT_GT(j["srgb"]["excess"].get<double>(), 0.0);
  ASSERT_EQ(j["files"].size(), 2u);
  const ImageF swatch = read_png(out + "/swatch.png");
  ASSERT_EQ(swatch.width, 128);
  const auto rgb8 = j["srgb"]["rgb8"];
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(std::lround(swatch.at(64, 64, k) * 255.0f), rgb8[k].get<int>(), 1) << "channel " << k;
  EXPECT_TRUE((swatch.at(0, 0, 0) == 0.0f && swatch.at(4, 0, 0) == 1.0f));  // the checkered border
  const std::string svg = read_file(out + "/spectrum.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("green"), std::string::npos);
  // Text mode says the same.
  const auto text = run_command({appfab(), "color", "measurement", green});
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("out of gamut: clipped"), std::string::npos) << text.out;
}

// The device file's LED spectra give H (camera::band_response); a file without them is refused.
TEST(ColorCli, BandResponsesComeFromTheDeviceFilesLedSpectra) {
  TempDir dir("color_cli");
  const std::string m = write_measurement(dir, "warm", {0.3, 0.4, 0.5, 0.6, 0.7});
  const std::string with = dir / "with.json", without = dir / "without.json";
  nlohmann::json g = camera::to_json(camera::default_device_geometry());
  write_file_atomic(with, g.dump());
  g.erase("leds");
  write_file_atomic(without, g.dump());
  const auto j = json_of(run_command({appfab(), "color", "measurement", m, "--geometry", with, "--json"}));
  EXPECT_NE(j["reconstruction"]["band_responses"].get<std::string>().find("LED spectra"), std::string::npos);
  EXPECT_GT(j["lab"]["b"].get<double>(), 5.0);  // rising towards red: a warm, yellowish colour
  const auto bad = run_command({appfab(), "color", "measurement", m, "--geometry", without});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("no LED spectra (field 'leds')"), std::string::npos) << bad.err;
}

// The colour of a recipe is P_Lab(c, d) of the library (recipe::RecipeColorModel, §3.7.1).
TEST(ColorCli, RecipeColourIsTheLibrarysPLab) {
  TempDir dir("color_cli");
  const fit::PigmentSet pigments = fit::table_a3_pigments();
  const std::string p = dir / "pigments.json", r = dir / "recipe.json";
  fit::write_pigments(p, pigments);
  recipe::Recipe rc;
  rc.name = "ochre";
  rc.concentrations = {{"white", 0.004}, {"yellow", 0.01}, {"red", 0.0005}};
  rc.thickness_mm = 10;
  nlohmann::json jr;
  recipe::to_json(jr, rc);
  write_file_atomic(r, jr.dump());
  const auto j =
      json_of(run_command({appfab(), "color", "recipe", r, "--pigments", p, "--illuminant", "A", "--json"}));
  const auto model = recipe::RecipeColorModel::with_defaults(pigments, fit::ForwardModel::at_eta(1.41), "A");
  const color::Lab expected = model.lab(pigments.concentration_vector(rc.concentrations), rc.thickness_mm);
  EXPECT_NEAR(j["lab"]["L"].get<double>(), expected.L, 1e-9);
  EXPECT_NEAR(j["lab"]["a"].get<double>(), expected.a, 1e-9);
  EXPECT_NEAR(j["lab"]["b"].get<double>(), expected.b, 1e-9);
  EXPECT_EQ(j["name"], "ochre");
  EXPECT_EQ(j["bands"].size(), 3u);
}

// Sharma, Wu and Dalal (2005), Table 1: pairs 1, 7 and 17 with their published ΔE00.
TEST(ColorCli, DeltaReproducesPublishedCiede2000Pairs) {
  struct Pair {
    const char *a, *b;
    double de00;
  };
  for (const Pair& p : {Pair{"50,2.6772,-79.7751", "50,0,-82.7485", 2.0425},
                        Pair{"50,0,0", "50,-1,2", 2.3669}, Pair{"50,2.5,0", "73,25,-18", 27.1492}}) {
    const auto j = json_of(run_command({appfab(), "color", "delta", "--lab", p.a, "--lab", p.b, "--json"}));
    EXPECT_NEAR(j["delta_e00"].get<double>(), p.de00, 1e-4) << p.a << " / " << p.b;
    const auto l1 = j["lab1"], l2 = j["lab2"];
    const double ab = std::hypot(
        l1[0].get<double>() - l2[0].get<double>(),
        std::hypot(l1[1].get<double>() - l2[1].get<double>(), l1[2].get<double>() - l2[2].get<double>()));
    EXPECT_NEAR(j["delta_e_ab"].get<double>(), ab, 1e-12);
  }
}

TEST(ColorCli, BadInputsAreClearErrorsAndUsageErrorsExit2) {
  TempDir dir("color_cli");
  const std::string m = write_measurement(dir, "gray", {0.5, 0.5, 0.5, 0.5, 0.5});
  auto expect = [](const CommandResult& r, int code, const std::string& text) {
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
  };
  expect(run_command({appfab(), "color", "measurement", m, "--illuminant", "F11"}), 1,
         "illuminant = 'F11': unknown");
  expect(run_command({appfab(), "color", "measurement", m, "--illuminant", "planck:0"}), 1,
         "temperature_k = 0");
  expect(run_command({appfab(), "color", "measurement", m, "--illuminant", "planck:-4700"}), 1,
         "temperature_k = -4700: must be > 0");
  expect(run_command({appfab(), "color", "delta", "--lab", "50,2", "--lab", "1,2,3"}), 2, "--lab");
  expect(run_command({appfab(), "color", "delta", "--lab", "50,x,0", "--lab", "1,2,3"}), 2, "--lab");
  expect(run_command({appfab(), "color", "delta", "--lab", "nan,0,0", "--lab", "1,2,3"}), 2, "--lab");
  expect(run_command({appfab(), "color", "delta", "--lab", "50,0,0"}), 2, "exactly two colours");
  expect(run_command({appfab(), "color", "measurement", dir / "missing.json"}), 1, "missing.json");
  expect(run_command({appfab(), "color", "recipe", m}), 2, "--pigments");
}

}  // namespace
}  // namespace appfab::testing
