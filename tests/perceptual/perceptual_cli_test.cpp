// `appfab recipe --perceptual` as a user runs it: the result reports both distances and ΔE00 of ρ
// under D65, A and the chosen illuminant; bad options are clear errors (exit 1) or usage errors (2).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "appfab/io/atomic_file.h"
#include "run_command.h"

namespace {
using appfab::testing::bin_path;
using appfab::testing::CommandResult;
using appfab::testing::run_command;

struct Files {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("appfab_perceptual_cli_" + std::to_string(::getpid()));
  std::string pigments = (dir / "p.json").string(), target = (dir / "m.json").string();
  Files() {
    std::filesystem::create_directories(dir);
    appfab::write_file_atomic((dir / "c.json").string(),
                              R"({"white": 0.002, "yellow": 0.0004, "red": 0.00002})");
    const std::string appfab = bin_path("appfab");
    EXPECT_EQ(run_command({appfab, "bench", "table-a3", "--out", pigments}).exit_code, 0);
    const auto r = run_command({appfab, "-q", "bench", "synth", "--concentrations", (dir / "c.json").string(),
                                "--photons", "5000", "--out", target});
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  ~Files() { std::filesystem::remove_all(dir); }
  CommandResult recipe(std::vector<std::string> extra) const {
    std::vector<std::string> argv{bin_path("appfab"), "-q",       "recipe", "--pigments",
                                  pigments,           "--target", target};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run_command(argv);
  }
};

const Files& files() {
  static Files f;
  return f;
}

TEST(PerceptualCli, ReportsBothDistancesAndDeltaEUnderThreeIlluminants) {
  const auto r = files().recipe({"--perceptual", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  const auto& p = doc["prediction"]["perceptual"];
  EXPECT_EQ(p["illuminant"], "planck:4700");
  EXPECT_EQ(p["reflectance_weight"].get<double>(), 1.0);
  EXPECT_EQ(p["translucency_weight"].get<double>(), 25.0);
  // F̃ of the perceptual recipe is not above that of the §3.5.4 recipe it starts from.
  EXPECT_LE(p["distance"]["total"].get<double>(), p["distance_of_start"]["total"].get<double>());
  for (const char* ill : {"D65", "A", "planck:4700"}) {
    ASSERT_TRUE(p["rho_delta_e00"].contains(ill)) << ill;
    EXPECT_GE(p["rho_delta_e00"][ill].get<double>(), 0.0);
  }
  EXPECT_EQ(p["rho_delta_e00"].size(), 3u);
  EXPECT_TRUE(doc["prediction"]["appearance_distance"].contains("total"));  // F of the perceptual recipe
  for (auto it = doc["concentrations"].begin(); it != doc["concentrations"].end(); ++it) {
    EXPECT_GE(it.value().get<double>(), 0.0) << it.key();
    EXPECT_LE(it.value().get<double>(), 0.05) << it.key();
  }
  // The illuminant chosen is reported once, beside D65 and A.
  const auto d65 = files().recipe({"--perceptual", "--illuminant", "D65", "--json"});
  ASSERT_EQ(d65.exit_code, 0) << d65.err;
  EXPECT_EQ(nlohmann::json::parse(d65.out)["prediction"]["perceptual"]["rho_delta_e00"].size(), 2u);
  // Text output names both distances.
  const auto text = files().recipe({"--perceptual", "--illuminant", "A"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("perceptual distance F~"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("appearance distance"), std::string::npos) << text.out;
}

TEST(PerceptualCli, BadOptionsAreClearErrors) {
  auto fails = [](const CommandResult& r, int code, const std::string& names) {
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
  };
  fails(files().recipe({"--perceptual", "--illuminant", "D50x"}), 1, "D50x");
  fails(files().recipe({"--perceptual", "--illuminant", "planck:-5"}), 1, "planck:-5");
  fails(files().recipe({"--perceptual", "--illuminant", "planck:0"}), 1, "planck:0");
  fails(files().recipe({"--perceptual", "--translucency-weight", "-1"}), 1, "translucency_weight = -1");
  fails(files().recipe({"--perceptual", "--reflectance-weight", "-0.5"}), 1, "reflectance_weight = -0.5");
  fails(files().recipe({"--perceptual", "--reflectance-weight", "0", "--translucency-weight", "0"}), 1,
        "both 0");
  fails(files().recipe({"--perceptual", "--translucency-weight", "nan"}), 2, "--translucency-weight");
  fails(files().recipe({"--perceptual", "--profile-r0-mm", "-1"}), 1, "profile_r0_mm = -1");
  fails(files().recipe({"--illuminant", "D65"}), 2, "--illuminant needs --perceptual");
  fails(files().recipe({"--profile-r0-mm", "0.9"}), 2, "--profile-r0-mm needs --perceptual");
}

}  // namespace
