// The planner's work limits (toolpath.h, "Work limits"; docs/conventions.md): steps below the
// machine's coordinate step and rasters or roughings past kMaxPlanToolpoints are refused, naming the
// field, before any toolpoint is computed; the line placement never returns an empty list.
#include <gtest/gtest.h>

#include <limits>

#include "../toolpath_internal.h"
#include "appfab/cam/toolpath.h"
#include "appfab/cam/verify.h"
#include "appfab/core/error.h"
#include "error_of.h"
#include "synthetic.h"

namespace appfab::cam {
namespace {

using appfab::testing::error_of;
using testing::flat_surface;

PlanOptions options(const std::string& tool, double stepover_mm, double stock_mm, double stock_z_mm) {
  PlanOptions o;
  o.tool = parse_tool(tool);
  o.stepover_mm = stepover_mm;
  o.stock.x_mm = o.stock.y_mm = stock_mm;
  o.stock.z_mm = stock_z_mm;
  return o;
}

// (hi - lo) / step as an int overflowed for a tiny step: no line at all, then back() on the empty
// vector (cam plan --stepover-mm 1e-9 crashed).
TEST(WorkLimits, LinePositionsNeverEmptyAndBounded) {
  EXPECT_EQ(detail::line_positions(0, 1, 0.25), (std::vector<double>{0, 0.25, 0.5, 0.75, 1}));
  EXPECT_EQ(detail::line_positions(0, 0.9, 0.5), (std::vector<double>{0, 0.5, 0.9}));
  EXPECT_EQ(detail::line_positions(2, 2 - 1e-6, 0.5), (std::vector<double>{2}));
  const std::string msg = error_of([] { detail::line_positions(0, 100, 1e-9); });
  EXPECT_NE(msg.find("lines every 1e-09 mm across 100 mm"), std::string::npos) << msg;
}

TEST(WorkLimits, StepsBelowTheMachinesCoordinateStepAreRefused) {
  const Machine egx = load_machine("roland-egx600");  // coordinate step 0.01 mm
  const HeightMap m = flat_surface(10, 0.05, 3.0f);
  std::string msg = error_of([&] { plan_toolpath(m, egx, options("ball:1", 1e-9, 20, 5)); });
  EXPECT_NE(msg.find("stepover_mm = 1e-09: the finishing step-over is below roland-egx600's coordinate step "
                     "of 0.01 mm"),
            std::string::npos)
      << msg;
  msg = error_of([&] { plan_toolpath(m, egx, options("ball:1", 0.005, 20, 5)); });
  EXPECT_NE(msg.find("stepover_mm = 0.005"), std::string::npos) << msg;

  PlanOptions rough = options("ball:1", 0.2, 20, 5);
  rough.rough = true;
  rough.rough_tool = parse_tool("flat:1e-9");
  msg = error_of([&] { plan_toolpath(m, egx, rough); });
  EXPECT_NE(msg.find("rough_stepover_mm = 4e-10: the roughing step-over (40 % of rough tool flat:1e-09)"),
            std::string::npos)
      << msg;
  rough.rough_tool = parse_tool("flat:3");
  rough.stepdown_mm = 1e-9;
  msg = error_of([&] { plan_toolpath(m, egx, rough); });
  EXPECT_NE(msg.find("stepdown_mm = 1e-09: the roughing step-down is below"), std::string::npos) << msg;

  // The coarser of the machine's step and the output's counts.
  const Machine gc = load_machine("generic-gcode");  // 0.001 mm
  PlanOptions fine = options("ball:1", 0.005, 20, 5);
  fine.output_step_mm = 0.01;  // RML-1 output for the G-code machine (0.001 mm)
  msg = error_of([&] { plan_toolpath(m, gc, fine); });
  EXPECT_NE(msg.find("stepover_mm = 0.005: the finishing step-over is below the output's coordinate step of "
                     "0.01 mm"),
            std::string::npos)
      << msg;
}

// A 0.001 mm step-over over a 100 mm lens is 1e5 lines of 1e4 toolpoints: hours of planning and
// days of milling. Refused at once, by the estimate.
TEST(WorkLimits, RasterAndRoughingPastTheToolpointLimitAreRefused) {
  const Machine gc = load_machine("generic-gcode");
  const HeightMap m = flat_surface(100, 0.05, 3.0f);
  std::string msg = error_of([&] { plan_toolpath(m, gc, options("ball:1", 0.001, 110, 5)); });
  EXPECT_NE(
      msg.find("stepover_mm = 0.001: the finishing raster over 101 x 101 mm at this step-over needs about"),
      std::string::npos)
      << msg;
  EXPECT_NE(msg.find("more than the planner's limit of 5e+07"), std::string::npos) << msg;

  PlanOptions rough = options("ball:1", 0.5, 110, 30);
  rough.rough = true;
  rough.rough_tool = parse_tool("flat:3");
  rough.stepdown_mm = 0.01;  // 2700 layers x 88 rows x 2060 toolpoints
  msg = error_of([&] { plan_toolpath(m, gc, rough); });
  EXPECT_NE(msg.find("stepdown_mm = 0.01: the roughing ("), std::string::npos) << msg;
  EXPECT_NE(msg.find("limit of 5e+07"), std::string::npos) << msg;
}

TEST(WorkLimits, ToolsWiderThanAnyMillAreRefusedInPlainNumbers) {
  const std::string msg = error_of([] { parse_tool("flat:1e308"); });
  EXPECT_NE(msg.find("tool diameter_mm = 1e+308: must be at most 100 mm"), std::string::npos) << msg;
  EXPECT_LT(msg.size(), 200u) << msg;
  PlanOptions o = options("ball:1", 0.2, 20, 5);
  o.rough = true;
  o.rough_tool = parse_tool("vbit:30:0.1");
  const std::string kind = error_of([&] { o.validate(); });
  EXPECT_NE(kind.find("rough tool 'vbit:30:0.1:3.175': must be a flat end mill"), std::string::npos) << kind;
}

// --gouge-tol-mm nan passed every comparison and switched the gouge check off.
TEST(WorkLimits, VerifyTolerancesAreFiniteNumbers) {
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), -0.1}) {
    VerifyOptions o;
    o.gouge_tol_mm = bad;
    const HeightMap m = flat_surface(4, 0.1, 1.0f);
    EXPECT_NE(error_of([&] {
                verify_toolpath("/nonexistent.nc", load_machine("generic-gcode"), {"ball:1"}, m, o);
              }).find("gouge_tol_mm"),
              std::string::npos)
        << bad;
  }
  VerifyOptions o;
  o.rapid_tol_mm = std::numeric_limits<double>::quiet_NaN();
  const HeightMap m = flat_surface(4, 0.1, 1.0f);
  EXPECT_NE(error_of([&] {
              verify_toolpath("/nonexistent.nc", load_machine("generic-gcode"), {"ball:1"}, m, o);
            }).find("rapid_tol_mm = nan"),
            std::string::npos);
}

}  // namespace
}  // namespace appfab::cam
