// appfab granular grain|medium|vpt end to end: files, fields, and the bad inputs of spec ch. 5.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_command.h"
#include "temp_dir.h"

namespace appfab::testing {
namespace {

namespace fs = std::filesystem;

// A binary STL of the unit cube [0, 1]^3, without its last `missing` faces. The default beam (the z
// axis) enters it at a vertex, where three faces meet: a degenerate entry the tracer must survive.
void write_cube_stl(const fs::path& path, int missing) {
  const float v[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0},
                         {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  std::ofstream out(path, std::ios::binary);
  const char header[80] = {};
  out.write(header, 80);
  const std::uint32_t n = 12 - std::uint32_t(missing);
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (std::uint32_t i = 0; i < n; ++i) {
    const float normal[3] = {0, 0, 0};
    out.write(reinterpret_cast<const char*>(normal), 12);
    for (int k = 0; k < 3; ++k) out.write(reinterpret_cast<const char*>(v[f[i][k]]), 12);
    const std::uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

struct GranularCli : ::testing::Test {
  std::string appfab = bin_path("appfab");
  TempDir tmp{"appfab_granular_cli"};
  const fs::path& dir = tmp.path;
};

TEST_F(GranularCli, GrainMediumVpt) {
  const std::string grain = (dir / "ice.json").string();
  auto r = run_command({appfab, "-q", "granular", "grain", "--ior", "1.31", "--radius-mm", "0.1", "--rays",
                        "100000", "--out", grain, "--plot", (dir / "ice.svg").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["hit_probability"].get<double>(), 1.0);
  EXPECT_NEAR(doc["albedo"].get<double>(), 1.0, 1e-12);
  EXPECT_GT(doc["g"].get<double>(), 0.7);
  EXPECT_TRUE(fs::exists(dir / "ice.svg"));
  std::ifstream in(grain);
  const auto file = nlohmann::json::parse(in);
  EXPECT_EQ(file["format"], "appfab.grain");
  EXPECT_EQ(file["phase_density"].size(), 180u);

  r = run_command({appfab, "granular", "medium", "--grain", grain, "--packing", "0.6", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = nlohmann::json::parse(r.out);
  // Void-corrected: 3 f P / (4 r (1 - f)) = 3 * 0.6 / (0.4 * 0.4) = 11.25 / mm.
  EXPECT_NEAR(m["sigma_t_per_mm"].get<double>(), 11.25, 1e-9);
  r = run_command({appfab, "granular", "medium", "--grain", grain, "--packing", "0.6", "--extinction",
                   "point", "--grain-radius-mm", "0.2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["sigma_t_per_mm"].get<double>(), 3 * 0.6 / 0.8, 1e-9);

  const std::string cube = (dir / "cube.stl").string();
  write_cube_stl(cube, 0);
  for (const std::string& shape : std::vector<std::string>{"half-space", "slab:2", "sphere:1", cube}) {
    r = run_command({appfab, "-q", "granular", "vpt", "--shape", shape, "--albedo", "0.99", "--photons",
                     "20000", "--da", "--json"});
    ASSERT_EQ(r.exit_code, 0) << shape << ": " << r.err;
    const auto v = nlohmann::json::parse(r.out);
    EXPECT_GT(v["reflectance"].get<double>(), 0.05) << shape;  // the cube: entered at a vertex
    EXPECT_NEAR(
        v["reflectance"].get<double>() + v["transmittance"].get<double>() + v["absorbed"].get<double>(), 1.0,
        0.02)
        << shape;
  }
}

TEST_F(GranularCli, BadInputsAreClearErrors) {
  const std::string grain = (dir / "g.json").string();
  auto r = run_command({appfab, "granular", "grain", "--absorption-per-mm", "-0.5", "--out", grain});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("negative absorption"), std::string::npos) << r.err;
  const std::string open = (dir / "open.stl").string();
  write_cube_stl(open, 1);
  r = run_command({appfab, "granular", "grain", "--shape", open, "--out", grain});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("the mesh is not closed"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(grain));
  r = run_command({appfab, "granular", "vpt", "--shape", open});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not closed"), std::string::npos) << r.err;

  r = run_command({appfab, "-q", "granular", "grain", "--rays", "10000", "--out", grain});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_command({appfab, "granular", "medium", "--grain", grain, "--packing", "0.74"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("packing = 0.74"), std::string::npos) << r.err;
  r = run_command({appfab, "granular", "medium", "--grain", grain});
  EXPECT_EQ(r.exit_code, 2);  // --packing is required: a usage error
  // A grain file with an albedo out of range names the file and the field.
  std::ifstream in(grain);
  auto doc = nlohmann::json::parse(in);
  doc["albedo"] = 1.5;
  const std::string bad = (dir / "bad.json").string();
  std::ofstream(bad) << doc.dump();
  r = run_command({appfab, "granular", "medium", "--grain", bad, "--packing", "0.5"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.json': albedo: 1.5: must be in [0, 1]"), std::string::npos) << r.err;
  r = run_command({appfab, "granular", "vpt", "--shape", "sphere:-1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("sphere.radius_mm"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace appfab::testing
