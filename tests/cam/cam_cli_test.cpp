// The `appfab cam` commands end to end, as a user runs them.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "appfab/io/heightmap.h"
#include "run_command.h"
#include "synthetic.h"

namespace appfab::cam {
namespace {

using appfab::testing::bin_path;
using appfab::testing::run_command;

TEST(CamCli, PlanThenVerifyGcodeAndRml) {
  const std::string dir = testing::temp_dir("cli");
  write_heightmap_exr(dir + "/mesa.exr", testing::mesa_surface(8, 0.1, 1.0, 2.0, 70, 3));
  for (const std::string fmt : {"gcode", "rml"}) {
    const std::string out = dir + "/mesa." + fmt;
    // Each machine takes one language (its profile's "language").
    const std::string machine = fmt == "rml" ? "roland-egx600" : "generic-gcode";
    auto r = run_command({bin_path("appfab"),
                          "cam",
                          "plan",
                          "--heightmap",
                          dir + "/mesa.exr",
                          "--machine",
                          machine,
                          "--tool",
                          "vbit:30:0.1:2",
                          "--stepover-mm",
                          "0.3",
                          "--stock-mm",
                          "14,14,4",
                          "--origin",
                          "stock-corner",
                          "--format",
                          fmt,
                          "--out",
                          out,
                          "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_GT(j["toolpoints"].get<long>(), 100);
    EXPECT_GT(j["estimated_minutes"].get<double>(), 0);
    EXPECT_NEAR(j["bounds_mm"]["z"]["max"].get<double>(), 5.0, 1e-9);  // safe Z above the stock top
    EXPECT_TRUE(j.contains("max_gouge_mm") && j.contains("scallop_mm"));
    r = run_command({bin_path("appfab"), "cam", "verify", "--toolpath", out, "--machine", machine, "--tool",
                     "vbit:30:0.1:2", "--against", dir + "/mesa.exr", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const auto v = nlohmann::json::parse(r.out);
    EXPECT_TRUE(v["ok"].get<bool>());
    EXPECT_LT(v["max_gouge_mm"].get<double>(), 0.01);
    EXPECT_TRUE(std::ifstream(out + ".verify.png").good());
  }
}

// A 6 mm mesa (<dir>/mesa.exr) planned for a V-bit on `machine` as `fmt` (gcode or rml) with the
// origin `origin`; returns the toolpath's path (<dir>/mesa.<fmt>).
std::string plan_small_mesa(const std::string& dir, const std::string& machine, const std::string& fmt,
                            const std::string& origin) {
  write_heightmap_exr(dir + "/mesa.exr", testing::mesa_surface(6, 0.1, 1.0, 2.0, 70, 2));
  const std::string out = dir + "/mesa." + fmt;
  const auto r = run_command({bin_path("appfab"), "cam", "plan", "--heightmap", dir + "/mesa.exr",
                              "--machine", machine, "--tool", "vbit:30:0.1:2", "--stepover-mm", "0.3",
                              "--stock-mm", "12,12,4", "--origin", origin, "--format", fmt, "--out", out});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

TEST(CamCli, VerifyExitsOneWhenALimitIsBroken) {
  const std::string dir = testing::temp_dir("cli1");
  const std::string out = plan_small_mesa(dir, "generic-gcode", "gcode", "model");
  // Verified with a bigger ball than the one planned for, the path gouges the design.
  const auto r = run_command({bin_path("appfab"), "cam", "verify", "--toolpath", out, "--machine",
                              "generic-gcode", "--tool", "flat:1", "--against", dir + "/mesa.exr"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("gouge"), std::string::npos) << r.out;
}

TEST(CamCli, BadInputsGiveClearErrors) {
  const std::string dir = testing::temp_dir("cli2");
  write_heightmap_exr(dir + "/tall.exr", testing::flat_surface(6, 0.1, 50.0f));
  auto r = run_command({bin_path("appfab"), "cam", "plan", "--heightmap", dir + "/tall.exr", "--tool",
                        "ball:1", "--stock-mm", "12,12,60", "--out", dir + "/t.rml"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("Z travel"), std::string::npos) << r.err;
  r = run_command({bin_path("appfab"), "cam", "plan", "--stl", dir + "/missing.stl", "--tool", "ball:1",
                   "--stock-mm", "12,12,6", "--out", dir + "/t.rml"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.stl"), std::string::npos) << r.err;
  r = run_command({bin_path("appfab"), "cam", "plan", "--heightmap", dir + "/tall.exr", "--tool", "drill:3",
                   "--stock-mm", "12,12,6", "--out", dir + "/t.rml"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("drill"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(dir + "/t.rml").good());  // nothing written on error
}

// A toolpath whose summary (<toolpath>.json) is damaged: `cam verify` names the summary and the field.
TEST(CamCli, VerifyNamesADamagedSummary) {
  const std::string dir = testing::temp_dir("cli3");
  const std::string out = plan_small_mesa(dir, "roland-egx600", "rml", "stock-corner");
  nlohmann::json j;
  std::ifstream(out + ".json") >> j;
  j["setup"].erase("stock_y0_mm");
  std::ofstream(out + ".json") << j.dump(2);
  const auto r = run_command({bin_path("appfab"), "cam", "verify", "--toolpath", out, "--machine",
                              "roland-egx600", "--tool", "vbit:30:0.1:2", "--against", dir + "/mesa.exr"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("appfab: error: '" + out + ".json': setup.stock_y0_mm: missing field\n"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace appfab::cam
