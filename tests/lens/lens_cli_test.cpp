// appfab lens example|design|simulate end to end: files, report fields, mesh checks, errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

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

}  // namespace
}  // namespace appfab::testing
