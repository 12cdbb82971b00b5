#include "appfab/cam/toolpath.h"

#include <gtest/gtest.h>

#include <cmath>

#include "appfab/cam/post.h"
#include "appfab/cam/verify.h"
#include "appfab/core/error.h"
#include "synthetic.h"

namespace appfab::cam {
namespace {

using testing::flat_surface;
using testing::mesa_surface;

PlanOptions basic(const std::string& tool, double stepover, double sx, double sy, double sz) {
  PlanOptions o;
  o.tool = parse_tool(tool);
  o.stepover_mm = stepover;
  o.stock.x_mm = sx, o.stock.y_mm = sy, o.stock.z_mm = sz;
  return o;
}

std::string error_of(const HeightMap& m, const Machine& mc, const PlanOptions& o) {
  try {
    plan_toolpath(m, mc, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Simplify, DropsCollinearPointsWithinTolerance) {
  std::vector<Move> pts;
  for (int k = 0; k <= 10; ++k) pts.push_back({MoveType::kFeed, k * 0.1, 0, 1 + 0.5 * k * 0.1, 5});
  EXPECT_EQ(simplify(pts, 1e-6).size(), 2u);
  pts[5].z_mm += 0.01;  // a bump bigger than the tolerance is kept
  const auto s = simplify(pts, 0.002);
  EXPECT_GT(s.size(), 2u);
  EXPECT_TRUE(std::any_of(s.begin(), s.end(), [&](const Move& m) { return m.x_mm == pts[5].x_mm; }));
  EXPECT_EQ(simplify(pts, 0.02).size(), 2u);
}

TEST(Estimate, UsesFeedsRapidsAndAxisLimits) {
  const Machine m = load_machine("roland-egx600");
  const Move from{MoveType::kRapid, 0, 0, 10, 0};
  // 60 mm rapid in X at 60 mm/s = 1 s; 10 mm feed at 5 mm/s = 2 s; 3 mm plunge at 2 mm/s = 1.5 s.
  const std::vector<Move> mv{
      {MoveType::kRapid, 60, 0, 10, 0}, {MoveType::kFeed, 60, 0, 7, 2}, {MoveType::kFeed, 70, 0, 7, 5}};
  EXPECT_NEAR(estimate_seconds(mv, m, from), 1.0 + 1.5 + 2.0, 1e-9);
}

TEST(Plan, FlatSurfaceFinishesExactlyOnTheSurface) {
  const HeightMap m = flat_surface(10, 0.05, 3.0f);
  const Machine mc = load_machine("generic-gcode");
  PlanOptions o = basic("ball:1", 0.25, 16, 16, 5);
  o.origin = Origin::kModel;
  const Plan plan = plan_toolpath(m, mc, o);
  ASSERT_EQ(plan.operations.size(), 1u);
  long cutting = 0;
  for (const auto& mv : plan.operations[0].moves) {
    if (mv.type != MoveType::kFeed) {
      EXPECT_NEAR(mv.z_mm, 10.0, 1e-9);  // rapids at safe Z = stock top 5 + 5
      continue;
    }
    ++cutting;
    // Exact at the samples; between samples the ball dips by its profile at the nearest sample
    // (at most p / sqrt(2) away).
    EXPECT_LE(mv.z_mm, 3.0 + 1e-6);
    EXPECT_GE(mv.z_mm, 3.0 - o.tool.profile_mm(std::hypot(0.025, 0.025)) - 1e-6);
    EXPECT_GE(mv.x_mm, -0.5 - 1e-9);  // centre within the footprint grown by R
    EXPECT_LE(mv.x_mm, 10.5 + 1e-9);
  }
  EXPECT_GT(cutting, 40);
  EXPECT_EQ(plan.summary.toolpoints, cutting);
  EXPECT_NEAR(plan.summary.scallop_mm, 0.5 - std::sqrt(0.25 - 0.125 * 0.125), 1e-12);
  EXPECT_LT(plan.summary.points_before_simplify / 10, plan.summary.points_before_simplify - cutting);
  EXPECT_GE(plan.summary.bounds_mm.z_min, 3.0 - o.tool.profile_mm(std::hypot(0.025, 0.025)) - 1e-5);
  EXPECT_LT(plan.summary.bounds_mm.z_min, 3.0);
  EXPECT_GT(plan.summary.estimated_minutes, 0);
}

TEST(Plan, OriginsShiftTheOutputFrame) {
  const HeightMap m = flat_surface(10, 0.1, 2.0f);
  const Machine mc = load_machine("generic-gcode");
  PlanOptions o = basic("flat:2", 1.0, 20, 18, 4);
  o.origin = Origin::kStockCorner;
  const Plan corner = plan_toolpath(m, mc, o);
  // Stock centred on the design: corner at (-5, -4); Z zero at the stock top (z = 4).
  EXPECT_NEAR(corner.setup.offset_x_mm, -5, 1e-9);
  EXPECT_NEAR(corner.setup.offset_y_mm, -4, 1e-9);
  EXPECT_NEAR(corner.summary.bounds_mm.z_min, -2.0, 1e-5);
  EXPECT_NEAR(corner.summary.bounds_mm.x_min, -0.95 + 5, 1e-6);  // first sample column >= -R
  o.origin = Origin::kStockCentre;
  const Plan centre = plan_toolpath(m, mc, o);
  EXPECT_NEAR(centre.summary.bounds_mm.x_min, -0.95 - 5, 1e-6);
  EXPECT_NEAR(centre.summary.bounds_mm.x_max + centre.summary.bounds_mm.x_min, 0, 0.1);  // within a pixel
  EXPECT_LE(centre.summary.bounds_mm.x_max, 6.0 + 1e-9);  // centres within the footprint grown by R
}

TEST(Plan, RoughingLayersStayAboveTheAllowance) {
  const HeightMap m = mesa_surface(12, 0.1, 1.0, 4.0, 60, 4);
  const Machine mc = load_machine("roland-egx600");
  PlanOptions o = basic("vbit:30:0.1:2", 0.3, 24, 24, 6);
  o.rough = true;
  o.rough_tool = parse_tool("flat:3");
  o.stepdown_mm = 1.5;
  o.allowance_mm = 0.3;
  const Plan plan = plan_toolpath(m, mc, o);
  ASSERT_EQ(plan.operations.size(), 2u);
  EXPECT_EQ(plan.operations[0].name, "rough");
  double zlow = 1e9;
  for (const auto& mv : plan.operations[0].moves) zlow = std::min(zlow, mv.z_mm);
  EXPECT_NEAR(zlow, 1.0 + 0.3, 1e-5);  // the last layer: floor + allowance
  // No roughing point closer than the allowance to the surface below it (flat tool, vertical),
  // except where the V-bit would meet that allowance above its cone: there (the mesa's rim, 4 mm
  // above the floor, taller than the 3.5 mm cone) it may cut down to the surface, never below. The
  // V-bit's tip is nowhere below the design within R_rough + R_vbit + 3 samples of the point (less
  // its profile at p / sqrt(2): the tip stands on the nearest sample at the least).
  const double cone = o.tool.cutting_length_mm();
  const int reach = static_cast<int>(std::ceil((1.5 + 1.0) / 0.1)) + 3;
  int kept = 0, cut_to_surface = 0;
  for (const auto& mv : plan.operations[0].moves) {
    if (mv.type != MoveType::kFeed) continue;
    const int i = static_cast<int>(std::floor(mv.x_mm / 0.1)),
              j = static_cast<int>(std::floor(mv.y_mm / 0.1));
    if (i >= 0 && j >= 0 && i < m.nx && j < m.ny) {
      float lo = 1.0f;  // the floor outside the map
      for (int b = j - reach; b <= j + reach; ++b)
        for (int a = i - reach; a <= i + reach; ++a)
          if (a >= 0 && b >= 0 && a < m.nx && b < m.ny) lo = std::min(lo, m.at(a, b));
      if (lo + cone - o.tool.profile_mm(0.1 / std::sqrt(2.0)) >= m.at(i, j) + 0.3) {
        EXPECT_GE(mv.z_mm, m.at(i, j) + 0.3 - 1e-4);
        ++kept;
      } else {
        EXPECT_GE(mv.z_mm, m.at(i, j) - 1e-4);
        ++cut_to_surface;
      }
    }
  }
  EXPECT_GT(kept, 0);
  EXPECT_GT(cut_to_surface, 0);
}

TEST(Plan, BadInputsAreClearErrors) {
  const Machine egx = load_machine("roland-egx600");
  HeightMap tall = flat_surface(10, 0.1, 45.0f);
  auto msg = error_of(tall, egx, basic("ball:1", 0.3, 20, 20, 50));
  EXPECT_NE(msg.find("Z travel"), std::string::npos) << msg;
  HeightMap m = flat_surface(10, 0.1, 3.0f);
  msg = error_of(m, egx, basic("ball:1", 0.3, 11, 20, 5));
  EXPECT_NE(msg.find("stock smaller than the lens"), std::string::npos) << msg;
  msg = error_of(m, egx, basic("ball:1", 0.3, 20, 20, 2));
  EXPECT_NE(msg.find("stock smaller than the lens"), std::string::npos) << msg;
  // A slot 0.2 mm wide, 1 mm deep along y at x = 5: a 1 mm ball cannot get in.
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i)
      if (std::abs(m.x_mm(i) - 5.0) < 0.1) m.at(i, j) = 2.0f;
  msg = error_of(m, egx, basic("ball:1", 0.3, 20, 20, 5));
  EXPECT_NE(msg.find("cannot reach a feature narrower than its tip at x = "), std::string::npos) << msg;
  EXPECT_TRUE(msg.find("x = 4.95 mm") != std::string::npos || msg.find("x = 5.05 mm") != std::string::npos)
      << msg;
  msg = error_of(m, egx, basic("ball:1", 1.2, 20, 20, 5));
  EXPECT_NE(msg.find("stepover_mm"), std::string::npos) << msg;
  PlanOptions fast = basic("ball:1", 0.3, 20, 20, 5);
  fast.tool.feed_mm_per_s = 500;
  msg = error_of(flat_surface(10, 0.1, 3.0f), egx, fast);
  EXPECT_NE(msg.find("feed"), std::string::npos) << msg;
}

TEST(Post, GcodeRoundTripsThroughTheVerifierParser) {
  const HeightMap m = mesa_surface(8, 0.1, 1.0, 2.0, 60, 3);
  const Machine mc = load_machine("generic-gcode");
  PlanOptions o = basic("vbit:30:0.1:2", 0.3, 16, 16, 4);
  o.job = "roundtrip";
  const Plan plan = plan_toolpath(m, mc, o);
  const std::string g = write_gcode(plan);
  EXPECT_NE(g.find("(appfab cam: job roundtrip)"), std::string::npos);
  EXPECT_NE(g.find("G21 G90"), std::string::npos);
  EXPECT_NE(g.find("M3"), std::string::npos);
  EXPECT_NE(g.find("(estimated time: "), std::string::npos);
  const auto parsed = parse_gcode_text(g, "roundtrip.nc");
  std::vector<Move> all;
  for (const auto& op : plan.operations) all.insert(all.end(), op.moves.begin(), op.moves.end());
  ASSERT_EQ(parsed.size(), all.size() + 2);  // + the initial and final climbs to safe Z
  for (std::size_t k = 0; k < all.size(); ++k) {
    const auto& p = parsed[k + 1];
    EXPECT_NEAR(p.x_mm + plan.setup.offset_x_mm, all[k].x_mm, 6e-4);
    // Z is rounded up to the 0.001 mm step, never down into the design.
    EXPECT_GE(p.z_mm + plan.setup.offset_z_mm, all[k].z_mm - 1e-9);
    EXPECT_LE(p.z_mm + plan.setup.offset_z_mm, all[k].z_mm + 1e-3 + 1e-9);
    EXPECT_EQ(p.rapid, all[k].type == MoveType::kRapid);
  }
}

TEST(Post, RmlUsesHundredthsOfAMillimetre) {
  const HeightMap m = flat_surface(6, 0.1, 2.0f);
  const Machine mc = load_machine("roland-egx600");
  PlanOptions o = basic("flat:2", 0.8, 12, 12, 3);
  o.origin = Origin::kModel;
  const Plan plan = plan_toolpath(m, mc, o);
  const std::string r = write_rml(plan);
  EXPECT_EQ(r.rfind(";;^IN;^PA;", 0), 0u);
  EXPECT_NE(r.find("!RC16000;!MC1;"), std::string::npos);
  EXPECT_NE(r.find(",200;"), std::string::npos);  // z = 2.00 mm
  const auto parsed = parse_rml_text(r, "t.rml");
  ASSERT_FALSE(parsed.empty());
  double zmin = 1e9;
  for (const auto& p : parsed) zmin = std::min(zmin, p.z_mm);
  EXPECT_NEAR(zmin, 2.0, 1e-9);
}

}  // namespace
}  // namespace appfab::cam
