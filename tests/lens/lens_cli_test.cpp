// appfab lens example|design|simulate end to end: files, report fields, mesh checks, errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "appfab/io/png.h"
#include "run_command.h"
#include "temp_dir.h"

namespace appfab::testing {
namespace {

namespace fs = std::filesystem;

struct LensCli : ::testing::Test {
  std::string appfab = bin_path("appfab");
  TempDir tmp{"appfab_lens_cli"};
  const fs::path& dir = tmp.path;
  nlohmann::json read_json(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
  }
};

TEST_F(LensCli, ExampleDesignSimulate) {
  auto r = run_command({appfab, "lens", "example", "--out", (dir / "ex").string(), "--size", "128"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string src = (dir / "ex" / "circles.png").string(), tgt = (dir / "ex" / "panda.png").string();
  r = run_command({appfab, "-q", "lens", "design", "--source", src, "--target", tgt, "--facets", "16",
                   "--microfacets", "5", "--out", (dir / "d").string(), "--seed", "7", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"lens.json", "surface.exr", "lens.stl", "lens.obj", "heightmap.exr", "heightmap.png",
                        "view.png", "heatmap.png", "surface.png", "report.json"})
    EXPECT_TRUE(fs::exists(dir / "d" / f)) << f;
  const auto rep = read_json(dir / "d" / "report.json");
  for (const char* k :
       {"psnr_db", "ssim", "seconds", "max_slope_deg", "thickness_mm_min", "thickness_mm_max"})
    EXPECT_TRUE(rep.contains(k)) << k;
  EXPECT_EQ(nlohmann::json::parse(r.out), rep);
  EXPECT_TRUE(rep["mesh"]["closed"].get<bool>());
  EXPECT_TRUE(rep["mesh"]["outward_oriented"].get<bool>());
  EXPECT_FALSE(rep["mesh"]["self_intersecting"].get<bool>());
  EXPECT_GT(rep["mesh"]["volume_mm3"].get<double>(), 0);
  EXPECT_NEAR(rep["thickness_mm_min"].get<double>(), 20.0, 1e-3);
  EXPECT_LE(rep["energy_after"].get<double>(), rep["energy_before"].get<double>());
  const auto lens = read_json(dir / "d" / "lens.json");
  EXPECT_EQ(lens["format"], "appfab.lens");
  EXPECT_EQ(lens["heightmap"], "heightmap.exr");
  EXPECT_EQ(lens["surface"], "surface.exr");
  // STL size: 84 + 50 bytes per face.
  EXPECT_EQ(fs::file_size(dir / "d" / "lens.stl"), 84 + 50 * rep["mesh"]["faces"].get<std::uintmax_t>());
  // The STL and OBJ are written beside the checks under "*.unchecked" names and renamed once the
  // checks pass: nothing of that kind (nor a temporary) is left behind.
  for (const auto& e : fs::directory_iterator(dir / "d")) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".unchecked"), std::string::npos) << name;
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
  }

  // The simulator, working from lens.json alone, reproduces the design's numbers.
  r = run_command({appfab, "-q", "lens", "simulate", "--lens", (dir / "d" / "lens.json").string(), "--source",
                   src, "--target", (dir / "d" / "target.png").string(), "--out", (dir / "v.png").string(),
                   "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto sim = nlohmann::json::parse(r.out);
  EXPECT_NEAR(sim["psnr_db"].get<double>(), rep["psnr_db"].get<double>(), 0.05);  // 8-bit target file
  EXPECT_TRUE(fs::exists(dir / "v.png"));
}

TEST_F(LensCli, BadInputExitsOneNamingTheProblem) {
  auto r = run_command({appfab, "lens", "example", "--out", (dir / "ex").string(), "--size", "64"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string src = (dir / "ex" / "circles.png").string();
  r = run_command({appfab, "lens", "design", "--source", src, "--target", src, "--facets", "8", "--ior",
                   "0.5", "--out", (dir / "d").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("ior"), std::string::npos) << r.err;
  std::ofstream(dir / "broken.json") << "{\"format\": \"appfab.lens\"";
  r = run_command({appfab, "lens", "simulate", "--lens", (dir / "broken.json").string(), "--source", src,
                   "--out", (dir / "v.png").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("broken.json"), std::string::npos) << r.err;
  r = run_command({appfab, "lens", "design", "--target", src, "--out", (dir / "d").string()});
  EXPECT_EQ(r.exit_code, 2);  // --source missing: a usage error
}

// §4.3.6 from the command line: a two-rotation lens, every view in the report, the simulator
// rendering each view of lens.json (version 2) again; and the variants' bad inputs.
TEST_F(LensCli, RotationLensReportsAndRendersEveryView) {
  auto r = run_command({appfab, "lens", "example", "--out", (dir / "ex").string(), "--size", "128"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string src = (dir / "ex" / "circles.png").string(), tgt = (dir / "ex" / "panda.png").string();
  r = run_command({appfab,      "-q",    "lens",          "design", "--source",    src,
                   "--target",  tgt,     "--target",      src,      "--rotations", "0,90",
                   "--facets",  "8",     "--microfacets", "3",      "--out",       (dir / "d").string(),
                   "--no-mesh", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rep = read_json(dir / "d" / "report.json");
  ASSERT_EQ(rep["views"].size(), 2u);
  EXPECT_EQ(rep["views"][1]["rotation_deg"], 90);
  EXPECT_EQ(rep["views"][1]["target"], 1);
  EXPECT_TRUE(fs::exists(dir / "d" / "view_1.png"));
  EXPECT_TRUE(fs::exists(dir / "d" / "target_1.png"));
  EXPECT_EQ(rep["thickness_budget"]["attempts"], 1);
  const auto lens = read_json(dir / "d" / "lens.json");
  EXPECT_EQ(lens["version"], 2);
  EXPECT_EQ(lens["views"].size(), 2u);
  r = run_command({appfab, "-q", "lens", "simulate", "--lens", (dir / "d" / "lens.json").string(), "--source",
                   src, "--target", (dir / "d" / "target.png").string(), "--target",
                   (dir / "d" / "target_1.png").string(), "--out", (dir / "v.png").string(), "--views-out",
                   (dir / "views").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto sim = nlohmann::json::parse(r.out);
  ASSERT_EQ(sim["views"].size(), 2u);
  for (int k = 0; k < 2; ++k)
    EXPECT_NEAR(sim["views"][k]["psnr_db"].get<double>(), rep["views"][k]["psnr_db"].get<double>(), 0.05)
        << k;
  EXPECT_TRUE(fs::exists(dir / "views" / "view_1.png"));
  EXPECT_TRUE(fs::exists(dir / "views" / "views.json"));

  // Bad inputs: one message naming the problem, exit 1.
  r = run_command({appfab, "lens", "example", "--out", (dir / "small").string(), "--size", "64"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string small = (dir / "small" / "circles.png").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"--source", src, "--source", small, "--target", tgt},
       "source 1: 64x64 differs from source 0 (128x128)"},
      {{"--source", src, "--target", tgt, "--target", tgt, "--target", tgt, "--rotations", "0,90"},
       "3 targets for 2 views"},
      {{"--source", src, "--target", tgt, "--eye", "50,50,30"}, "eye_mm = 30: must be above the lens"},
      {{"--source", src, "--target", tgt, "--view", "50,50,400", "--view", "80,50,35"},
       "view 1 eye_mm = 35: must be above the lens"},
      {{"--source", src, "--target", tgt, "--rotations", "0,45", "--target", tgt}, "--rotations = 45"}};
  for (const auto& [args, says] : bad) {
    std::vector<std::string> cmd = {appfab, "lens",      "design", "--facets",
                                    "8",    "--no-mesh", "--out",  (dir / "bad").string()};
    cmd.insert(cmd.end(), args.begin(), args.end());
    r = run_command(cmd);
    EXPECT_EQ(r.exit_code, 1) << says;
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "bad")) << says;
  }
  r = run_command({appfab, "lens", "simulate", "--lens", (dir / "d" / "lens.json").string(), "--source", src,
                   "--target", tgt, "--out", (dir / "v2.png").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("shows 2 target(s), 1 given"), std::string::npos) << r.err;
}

// appfab lens universal (§4.4): the lens, a source per target at its dpi, views and the report;
// a mask of the wrong size and a --for mill tool that is not a V-bit are errors naming them.
TEST_F(LensCli, UniversalLensWritesPrintableSources) {
  auto r = run_command({appfab, "lens", "example", "--out", (dir / "ex").string(), "--size", "256"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string panda = (dir / "ex" / "panda.png").string(),
                    circles = (dir / "ex" / "circles.png").string();
  r = run_command({appfab, "-q", "lens", "universal", "--target", panda, "--target", circles, "--source-px",
                   "256", "--microfacets", "5", "--out", (dir / "u").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rep = read_json(dir / "u" / "report.json");
  EXPECT_EQ(nlohmann::json::parse(r.out), rep);
  EXPECT_EQ(rep["format"], "appfab.lens_universal_report");
  EXPECT_EQ(rep["coverage_histogram"].size(), 2u);  // 0 or 1 facet on every source pixel
  ASSERT_EQ(rep["targets"].size(), 2u);
  for (int k = 1; k <= 2; ++k) {
    const std::string tag = std::to_string(k);
    for (const std::string& f : {"source_" + tag + ".png", "view_" + tag + ".png", "target_" + tag + ".png"})
      EXPECT_TRUE(fs::exists(dir / "u" / f)) << f;
    // 256 px over the 100 mm lens: 65.02 dpi, in the PNG's pHYs chunk.
    EXPECT_NEAR(read_png_dpi((dir / "u" / ("source_" + tag + ".png")).string()), 256 / 100.0 * 25.4, 0.0127);
    // 5 × 5 micro-facets see each source pixel from places far apart: a coarse view (the library test
    // asserts the quality at 11 × 11).
    EXPECT_GT(rep["targets"][k - 1]["psnr_db"].get<double>(), 12.0);
  }
  // The lens reads as any lens: the simulator reproduces the report's PSNR from lens.json.
  r = run_command({appfab, "-q", "lens", "simulate", "--lens", (dir / "u" / "lens.json").string(), "--source",
                   (dir / "u" / "source_1.png").string(), "--target", (dir / "u" / "target_1.png").string(),
                   "--out", (dir / "uv.png").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["psnr_db"].get<double>(),
              rep["targets"][0]["psnr_db"].get<double>(),
              0.3);  // 8-bit source and target files
  r = run_command({appfab, "lens", "universal", "--target", panda, "--mask",
                   (dir / "ex" / "panda.png").string(), "--source-px", "512", "--out",
                   (dir / "bad").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is 256x256, the source is 512x512"), std::string::npos) << r.err;
  r = run_command({appfab, "lens", "design", "--source", circles, "--target", panda, "--facets", "8", "--for",
                   "mill", "--tool", "ball:1", "--out", (dir / "m").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--tool = 'ball:1'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace appfab::testing
