// `appfab cam plan|verify` bind their flags straight into the library's options: the defaults the
// help shows are the ones cam::PlanOptions, cam::VerifyOptions and the cam headers carry (one
// place for each), and each flag lands in its field (the CLI's toolpath is byte for byte the one the
// library plans with those fields set).
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "appfab/cam/machine.h"
#include "appfab/cam/post.h"
#include "appfab/cam/surface.h"
#include "appfab/cam/toolpath.h"
#include "appfab/cam/verify.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/heightmap.h"
#include "run_command.h"
#include "temp_dir.h"

namespace appfab::testing {
namespace {

// The help line of an option, from its name to the end of the line ("" when absent).
std::string help_line(const std::string& help, const std::string& option) {
  const std::size_t at = help.find("  " + option + " ");
  if (at == std::string::npos) return "";
  return help.substr(at + 2, help.find('\n', at) - at - 2);
}

// CLI11's rendering of a default (capture_default_str: operator<< at the stream's defaults).
template <typename T>
std::string shown(const T& v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

TEST(CamDefaults, PlanHelpShowsThePlanOptionsDefaults) {
  const auto r = run_command({bin_path("appfab"), "cam", "plan", "--help"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cam::PlanOptions o;
  const std::pair<std::string, std::string> expected[] = {
      {"--stepover-mm", "FLOAT=" + shown(o.stepover_mm)},
      {"--stepdown-mm", "FLOAT=" + shown(o.stepdown_mm)},
      {"--allowance-mm", "FLOAT=" + shown(o.allowance_mm)},
      {"--clamp-margin-mm", "FLOAT=" + shown(o.stock.clamp_margin_mm)},
      {"--safe-clearance-mm", "FLOAT=" + shown(o.stock.safe_clearance_mm)},
      {"--chord-tol-mm", "FLOAT=" + shown(o.chord_tol_mm)},
      {"--reach-tol-mm", "FLOAT=" + shown(o.reach_tol_mm)},
      {"--stl-pixel-mm", "FLOAT=" + shown(cam::kDefaultSurfacePixelMm)},
      {"--job", "TEXT=" + o.job},
      {"--origin", "TEXT=" + cam::origin_name(o.origin)},
      {"--raster", "TEXT=" + cam::raster_name(o.raster)},
      {"--machine", std::string("TEXT=") + cam::kDefaultMachine},
      {"--tool", std::string("TEXT=") + cam::kDefaultFinishingTool}};
  for (const auto& [option, value] : expected) {
    const std::string line = help_line(r.out, option);
    EXPECT_EQ(line.rfind(option + " " + value, 0), 0u) << option << ": '" << line << "'";
  }
}

TEST(CamDefaults, VerifyHelpShowsTheVerifyOptionsDefaults) {
  const auto r = run_command({bin_path("appfab"), "cam", "verify", "--help"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cam::VerifyOptions o;
  for (const auto& [option, value] :
       {std::pair<std::string, std::string>{"--gouge-tol-mm", "FLOAT=" + shown(o.gouge_tol_mm)},
        {"--stl-pixel-mm", "FLOAT=" + shown(cam::kDefaultSurfacePixelMm)},
        {"--machine", std::string("TEXT=") + cam::kDefaultMachine}}) {
    const std::string line = help_line(r.out, option);
    EXPECT_EQ(line.rfind(option + " " + value, 0), 0u) << option << ": '" << line << "'";
  }
}

TEST(CamDefaults, EveryPlanFlagLandsInItsField) {
  const TempDir dir("appfab_cam_flags");
  const std::string exr = dir / "dome.exr", out = dir / "cli.nc", lib = dir / "lib.nc";
  write_heightmap_exr(exr, cam::test_surface("dome", 6, 0.1));
  const auto r = run_command({bin_path("appfab"),
                              "cam",
                              "plan",
                              "--heightmap",
                              exr,
                              "--machine",
                              "generic-gcode",
                              "--tool",
                              "vbit:60:0.2:3",
                              "--rough-tool",
                              "flat:2",
                              "--stepover-mm",
                              "0.35",
                              "--stepdown-mm",
                              "1.5",
                              "--allowance-mm",
                              "0.25",
                              "--clamp-margin-mm",
                              "0.5",
                              "--safe-clearance-mm",
                              "3",
                              "--chord-tol-mm",
                              "0.003",
                              "--reach-tol-mm",
                              "0.2",
                              "--raster",
                              "both",
                              "--origin",
                              "stock-centre",
                              "--no-cusp-fill",
                              "--job",
                              "flags",
                              "--stock-mm",
                              "16,17,5",
                              "--out",
                              out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  cam::PlanOptions o;
  o.tool = cam::parse_tool("vbit:60:0.2:3");
  o.rough = true;
  o.rough_tool = cam::parse_tool("flat:2");
  o.stepover_mm = 0.35, o.stepdown_mm = 1.5, o.allowance_mm = 0.25;
  o.stock = {16, 17, 5, 0.5, 3};
  o.chord_tol_mm = 0.003, o.reach_tol_mm = 0.2;
  o.raster = cam::Raster::kBoth, o.origin = cam::Origin::kStockCentre, o.cusp_fill = false, o.job = "flags";
  o.output_step_mm = cam::output_step_mm(cam::Language::kGcode);
  const cam::Machine machine = cam::load_machine("generic-gcode");
  cam::write_plan(cam::plan_toolpath(cam::load_surface(exr).map, machine, o), lib, cam::Language::kGcode);
  EXPECT_EQ(read_file(out), read_file(lib));
  // One field off shows: the default clamp margin gives another file.
  o.stock.clamp_margin_mm = cam::PlanOptions{}.stock.clamp_margin_mm;
  cam::write_plan(cam::plan_toolpath(cam::load_surface(exr).map, machine, o), lib, cam::Language::kGcode);
  EXPECT_NE(read_file(out), read_file(lib));
}

TEST(CamDefaults, RasterNamesRoundTrip) {
  for (const cam::Raster r : {cam::Raster::kX, cam::Raster::kY, cam::Raster::kBoth})
    EXPECT_EQ(cam::parse_raster(cam::raster_name(r)), r);
  for (const cam::Origin o : {cam::Origin::kModel, cam::Origin::kStockCorner, cam::Origin::kStockCentre})
    EXPECT_EQ(cam::parse_origin(cam::origin_name(o)), o);
  EXPECT_EQ(cam::output_step_mm(cam::Language::kRml1), 0.01);
  EXPECT_EQ(cam::output_step_mm(cam::Language::kGcode), 0.001);
}

}  // namespace
}  // namespace appfab::testing
