// One lens design through the three CAM inputs: `appfab cam plan` from its lens.json, its EXR height
// map and its STL (the mesh a printer or another tool would get), each checked by `appfab cam
// verify` against the same input. The planner's own gouge figure (max_gouge_mm in its JSON) and
// the verifier's must agree: no gouge beyond the verifier's tolerance anywhere on the design, its
// edge columns and rows included (the verifier compares every sample of the footprint).
//
// The STL route used to gouge at the lens's edge (10.7 mm on the full-size lens, 2.6 mm on this
// one) while the planner reported 0.002 mm: the STL's raster has the pixel 0.05 mm and the 1 mm
// ball's radius is ten pixels, so the planner's first toolpoint column stands exactly R from the
// edge's first sample column; a move between two toolpoints along that column passed the sample at
// R (which the verifier, r <= R, counts as cut) while both its ends lay a hair beyond R and dropped
// to the floor.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "run_command.h"
#include "temp_dir.h"

namespace appfab::testing {
namespace {

namespace fs = std::filesystem;

struct CamRoutes : ::testing::Test {
  std::string appfab = bin_path("appfab");
  TempDir tmp{"appfab_cam_routes"};
  const fs::path& dir = tmp.path;
};

TEST_F(CamRoutes, LensJsonExrAndStlPlanAndVerifyWithoutGouge) {
  const std::string data = APPFAB_TEST_DATA_DIR;
  const std::string lens = (dir / "L").string();
  // 4 x 4 facets, 10 mm, 2 to 6 mm thick: walls 2-4 mm tall at the lens's edge.
  auto r = run_command({appfab,
                        "-q",
                        "lens",
                        "design",
                        "--source",
                        data + "/lens/circles.png",
                        "--target",
                        data + "/lens/panda.png",
                        "--facets",
                        "4",
                        "--microfacets",
                        "5",
                        "--lens-mm",
                        "10",
                        "--base-mm",
                        "2",
                        "--max-thickness-mm",
                        "6",
                        "--seed",
                        "1",
                        "--out",
                        lens});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  struct Route {
    const char *option, *file;
  };
  for (const Route& route :
       {Route{"--lens", "lens.json"}, Route{"--heightmap", "heightmap.exr"}, Route{"--stl", "lens.stl"}}) {
    for (const char* format : {"gcode", "rml"}) {
      SCOPED_TRACE(std::string(route.option) + " " + format);
      const std::string input = lens + "/" + route.file;
      const std::string out = (dir / (std::string(route.file) + "." + format)).string();
      const std::string machine = std::string(format) == "gcode" ? "generic-gcode" : "roland-egx600";
      r = run_command({appfab,           "-q",    "cam",        "plan",     route.option,    input,
                       "--machine",      machine, "--tool",     "ball:1.0", "--stepover-mm", "0.5",
                       "--reach-tol-mm", "5",     "--stock-mm", "20,20,10", "--format",      format,
                       "--out",          out,     "--json"});
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const auto plan = nlohmann::json::parse(r.out);
      r = run_command({appfab, "cam", "verify", "--toolpath", out, "--machine", machine, "--tool", "ball:1.0",
                       "--against", input, "--json"});
      const auto ver = nlohmann::json::parse(r.out);
      const std::string where = "verifier: gouge " + ver["max_gouge_mm"].dump() + " mm at " +
                                ver["max_gouge_at_mm"].dump() + ", " + ver["violations"].dump();
      EXPECT_EQ(r.exit_code, 0) << where;
      EXPECT_TRUE(ver["ok"].get<bool>()) << where;
      const double planned = plan["max_gouge_mm"].get<double>(), verified = ver["max_gouge_mm"].get<double>();
      EXPECT_LT(planned, 0.01);
      EXPECT_LT(verified, 0.01) << where;
      // The two figures agree to within the writer's rounding of Z (up, 0.01 mm for RML-1).
      EXPECT_NEAR(planned, verified, 0.01) << where;
      // The tool went round the lens down to its floor: the verifier saw the whole design cut.
      EXPECT_GT(ver["cutting_moves"].get<long>(), 1000);
    }
  }
}

}  // namespace
}  // namespace appfab::testing
