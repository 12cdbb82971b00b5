// Cusp fill: beside a step or wall parallel to the raster the lines leave more than the scallop
// above the reachable surface; the planner's extra segments bring it back to the scallop. Checked
// through the independent verifier (its own simulation and reachable surface).
#include "appfab/cam/cusp_fill.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "appfab/cam/post.h"
#include "appfab/cam/verify.h"
#include "synthetic.h"

namespace appfab::cam {
namespace {

using testing::temp_dir;

// What the verifier may see above the scallop on these RML-1 jobs: Z is written rounded up to the
// 0.01 mm output step, and the simplified moves stay within chord_tol_mm (0.002 mm) of the
// toolpoints they replace; the planner's estimate is on the verifier's own grid.
constexpr double kRmlTolMm = 0.01 + 0.002;

// Along X (parallel to the raster lines): a plane falling by `slope` per mm in +y, then at y = yc a
// wall of wall_deg rising h mm.
HeightMap crease_surface(double w_mm, double p, double slope, double wall_deg, double h, double yc) {
  const int n = static_cast<int>(std::lround(w_mm / p));
  HeightMap m(n, n, p, 0, 0);
  const double ws = std::tan(wall_deg * 3.14159265358979323846 / 180);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double y = m.y_mm(j);
      m.at(i, j) = static_cast<float>(3 + slope * (w_mm - y) + std::clamp((y - yc) * ws, 0.0, h));
    }
  return m;
}

VerifyReport plan_verify(const HeightMap& m, PlanOptions o, const std::vector<std::string>& tools,
                         const std::string& name, Plan* plan_out) {
  const Machine mc = load_machine("roland-egx600");
  const Plan plan = plan_toolpath(m, mc, o);
  const std::string path = temp_dir("cusp") + "/" + name;
  write_plan(plan, path, Language::kRml1);
  *plan_out = plan;
  return verify_toolpath(path, mc, tools, m);
}

TEST(CuspFill, StepAlongTheRasterLeavesAtMostTheScallop) {
  // The raster line nearest the step rides on its top edge; the tool position that cuts the fillet
  // at its foot lies between two lines. Without the fill this left up to 0.31 mm (scallop 0.187 mm)
  // for a vertical 0.6 mm step and 0.27 mm for a 76-degree wall (steeper than the V-bit's 75-degree
  // flank) at the foot of a 0.56 slope: the facet steps of the full-size lens.
  struct Case {
    double slope, wall_deg, yc;
  };
  double worst_without = 0;
  for (const Case c : {Case{0, 90, 4.1}, Case{0, 90, 4.15}, Case{0.56, 76, 4.15}}) {
    const HeightMap m = crease_surface(8, 0.05, c.slope, c.wall_deg, 0.6, c.yc);
    PlanOptions o;
    o.tool = parse_tool("vbit:30:0.1");
    o.stepover_mm = 0.2;
    o.stock.x_mm = o.stock.y_mm = 16;
    o.stock.z_mm = m.z_range().second + 0.1;
    o.output_step_mm = 0.01;
    o.reach_tol_mm = 10;  // the vertical step's corner is narrower than the tip
    for (const bool fill : {true, false}) {
      o.cusp_fill = fill;
      Plan plan;
      const auto rep = plan_verify(m, o, {"vbit:30:0.1"}, fill ? "crease.rml" : "crease0.rml", &plan);
      const std::string what = "slope " + std::to_string(c.slope) + ", wall " + std::to_string(c.wall_deg) +
                               " deg at y " + std::to_string(c.yc) + (fill ? "" : ", no fill");
      EXPECT_TRUE(rep.ok()) << what << ": " << (rep.violations.empty() ? "" : rep.violations[0].message);
      EXPECT_LT(rep.gouge.mm, 0.01) << what;
      if (fill) {
        EXPECT_GT(plan.summary.cusp_fill_segments, 0) << what;
        EXPECT_LE(rep.reachable_deviation.mm, plan.summary.scallop_mm + kRmlTolMm)
            << what << " at " << rep.reachable_deviation.x_mm << ", " << rep.reachable_deviation.y_mm;
        EXPECT_LE(plan.summary.cusp_excess_mm, plan.summary.scallop_mm + 1e-6) << what;
      } else {
        EXPECT_EQ(plan.summary.cusp_fill_segments, 0) << what;
        worst_without = std::max(worst_without, rep.reachable_deviation.mm);
      }
    }
  }
  // The surfaces reproduce the excess (the planner without the fill is the planner before it).
  EXPECT_GT(worst_without, parse_tool("vbit:30:0.1").scallop_height_mm(0.2) + 0.1);
}

TEST(CuspFill, FootOfAWallTallerThanTheConeIsCut) {
  // A block 5 mm above its floor in the middle of the map, taller than the V-bit's 3.5 mm cone: at the
  // foot of its walls along X the tool reaches the floor only from centres between R from the wall's
  // top edge (nearer, the edge holds the tip up) and R from the foot's cell, a strip narrower than a
  // pixel that 0.3 mm lines miss (the full-size lens's rim: 4.27 mm left above the reachable surface
  // before the roughing cut the wall's foot itself).
  for (const double y0 : {2.0, 2.1}) {
    HeightMap m(120, 120, 0.05, 0, 0, 1.0f);
    for (int j = 0; j < m.ny; ++j)
      for (int i = 0; i < m.nx; ++i)
        if (m.y_mm(j) > y0 && m.y_mm(j) < y0 + 2 && m.x_mm(i) > 2 && m.x_mm(i) < 4) m.at(i, j) = 6.0f;
    PlanOptions o = testing::rough_finish_options("vbit:30:0.1:2", "flat:1", 0.3, 12, 7, 0.01);
    o.reach_tol_mm = 10;  // the foot's corner is narrower than the tip
    for (const bool fill : {true, false}) {
      o.cusp_fill = fill;
      Plan plan;
      const auto rep =
          plan_verify(m, o, {"flat:1", "vbit:30:0.1:2"}, fill ? "block.rml" : "block0.rml", &plan);
      const std::string what = "block from y " + std::to_string(y0) + (fill ? "" : ", no fill");
      EXPECT_LT(rep.gouge.mm, 0.01) << what << " at " << rep.gouge.x_mm << ", " << rep.gouge.y_mm;
      // With or without the fill: the roughing now cuts the foot itself (its contour pass along the
      // wall; with the roughing before it, more than 1 mm stayed there without the fill).
      EXPECT_LE(rep.reachable_deviation.mm, plan.summary.scallop_mm + kRmlTolMm)
          << what << " at " << rep.reachable_deviation.x_mm << ", " << rep.reachable_deviation.y_mm;
      EXPECT_TRUE(rep.ok()) << what << ": " << (rep.violations.empty() ? "" : rep.violations[0].message);
    }
  }
}

TEST(CuspFill, ReachEnvelopeEqualsTheVerifiersReachableSurface) {
  // Two independent implementations of the opening (the planner's from its drop-cutter, the
  // verifier's own) agree on a random surface.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.5f);
  HeightMap m(50, 40, 0.05, 1.0, -2.0);
  for (float& z : m.z_mm) z = u(rng);
  const std::string spec = "vbit:30:0.1:1.03";  // R = 0.515 mm: no sample exactly at R
  const DropCutter dc(m, parse_tool(spec), m.z_range().first);
  const ReachEnvelope re = reach_envelope(dc);
  const HeightMap vr = reachable_surface(m, verifier_tool(spec));
  ASSERT_EQ(re.env.size(), vr.z_mm.size());
  double worst = 0;
  for (std::size_t c = 0; c < re.env.size(); ++c)
    worst = std::max(worst, std::abs(double(re.env[c]) - vr.z_mm[c]));
  EXPECT_LT(worst, 1e-5);
}

TEST(CuspFill, EstimateOnAFlatIsTheScallopAndFillsTheCuspsMidway) {
  // Lines 0.3 mm apart over a flat, at y = -0.975 + 0.3 k: the cusps midway between them fall on
  // sample rows (p = 0.05), where the estimate is the scallop formula's height.
  const HeightMap m = testing::flat_surface(4, 0.05, 2.0f);
  const Tool t = parse_tool("vbit:30:0.1:2");
  const DropCutter dc(m, t, 2.0);
  const ReachEnvelope re = reach_envelope(dc);
  CuspEstimate est(dc, re);
  for (int k = 0; k <= 20; ++k) {
    RasterLine l;
    l.across_mm = -0.975 + 0.3 * k, l.k0 = -re.K, l.shift_mm = 0;
    l.tip_mm.assign(static_cast<std::size_t>(m.nx + 2 * re.K), 2.0f);
    est.add(true, l);
  }
  const double scallop = t.scallop_height_mm(0.3);
  EXPECT_NEAR(est.max_excess_mm(), scallop, 1e-5);
  const auto same = [](double v) { return v; };
  EXPECT_TRUE(est.fills(true, scallop + 1e-4, same).empty());
  // Asked for less, it puts a line through every cusp row (on the flat every position is as good:
  // the nearest, the cusp's own, is taken), along the whole map.
  const auto segs = est.fills(true, scallop - 0.01, same);
  ASSERT_EQ(segs.size(), 14u);  // cusps at y = 0.075 + 0.3 k inside the 4 mm map
  for (std::size_t k = 0; k < segs.size(); ++k) {
    EXPECT_NEAR(segs[k].across_mm, 0.075 + 0.3 * static_cast<double>(k), 1e-9);
    EXPECT_NEAR(segs[k].u0_mm, 0.025 - 0.5 * t.radius_mm(), 1e-9);
    EXPECT_NEAR(segs[k].u1_mm, 3.975 + 0.5 * t.radius_mm(), 1e-9);
  }
}

}  // namespace
}  // namespace appfab::cam
