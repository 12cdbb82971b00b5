// The mill-aware design mode through the CAM (lens/mill_mode.h): a small lens designed for the
// 30-degree V-bit is planned with the planner's default reach tolerance and verified independently;
// the same lens designed for the printer is refused by that tolerance.
#include <gtest/gtest.h>

#include <cstdio>

#include "appfab/cam/post.h"
#include "appfab/cam/surface.h"
#include "appfab/cam/toolpath.h"
#include "appfab/cam/verify.h"
#include "appfab/core/error.h"
#include "appfab/lens/design.h"
#include "appfab/lens/example.h"
#include "appfab/lens/mill_mode.h"
#include "synthetic.h"

namespace appfab::cam {
namespace {

TEST(MillMode, VBitReachesTheWholeMillDesignedLens) {
  lens::LensSetup setup;
  setup.lens_mm = 24;
  setup.facets = 8;
  setup.microfacets = 3;
  setup.base_thickness_mm = 6;
  setup.max_thickness_mm = 12;
  setup.source_width_mm = 30;
  const ImageF source = lens::random_circles(80, 60, 5);
  const ImageF target = lens::picture(64);  // unrelated to the source: facets refract every way
  lens::MillOptions mill;                   // the V-bit vbit:30:0.1
  lens::DesignOptions o;
  o.matching.scales = {1.0};
  o.anneal = false;
  const int q = lens::mill_samples_per_facet(setup, mill);
  o.heights.samples_per_facet = q;
  o.heights.transition_fraction = 1.0 / q;
  const lens::DesignResult d = lens::design_lens(setup, source, target, o);
  lens::MillSummary ms;
  const lens::LensSurface milled = lens::mill_surface(d.surface, mill, &ms);
  EXPECT_GT(ms.max_fill_mm, 0.1);  // there were steps to shape
  EXPECT_LE(milled.max_z(), setup.max_thickness_mm);
  const Machine egx = load_machine("roland-egx600");
  PlanOptions po =
      testing::rough_finish_options("vbit:30:0.1", "flat:3", 0.3, 34, setup.max_thickness_mm + 1, 0.01);
  po.stepdown_mm = 2.5;
  ASSERT_EQ(po.reach_tol_mm, PlanOptions{}.reach_tol_mm);  // the default: no --reach-tol-mm

  // The printer's design (2 % transition strips) of the same pair leaves more material the V-bit
  // cannot reach (the reachable surface of the verifier, verify.h).
  lens::DesignOptions printer = o;
  printer.heights = lens::HeightOptions{};
  printer.heights.samples_per_facet = q;  // as finely sampled, so the CAM's map shows its steps
  const lens::DesignResult dp = lens::design_lens(setup, source, target, printer);
  const std::string pdir = testing::temp_dir("print_mode");
  lens::write_lens_files(pdir, setup, dp.chosen, dp.surface, &dp);
  auto unreachable_mm = [](const HeightMap& m) {
    const HeightMap env = reachable_surface(m, verifier_tool("vbit:30:0.1"));
    double worst = 0;
    for (std::size_t k = 0; k < m.z_mm.size(); ++k)
      worst = std::max(worst, static_cast<double>(env.z_mm[k] - m.z_mm[k]));
    return worst;
  };
  const Surface print_map = load_surface(pdir + "/lens.json");
  const double print_unreached = unreachable_mm(print_map.map);
  EXPECT_THROW(plan_toolpath(print_map.map, egx, po), Error);  // needs --reach-tol-mm

  const std::string dir = testing::temp_dir("mill_mode");
  lens::write_lens_files(dir, setup, d.chosen, milled, nullptr);
  const Surface s = load_surface(dir + "/lens.json");
  const Plan plan = plan_toolpath(s.map, egx, po);
  write_plan(plan, dir + "/lens.rml", Language::kRml1);
  const VerifyReport rep = verify_toolpath(dir + "/lens.rml", egx, {"flat:3", "vbit:30:0.1"}, s.map);
  EXPECT_TRUE(rep.ok()) << (rep.violations.empty() ? "" : rep.violations[0].message);
  EXPECT_LT(rep.gouge.mm, 0.01);
  // Unreached: no deeper than a groove as wide as the tip flat (0.1 mm) between flanks at the
  // design's steepest slope leaves, (0.1 / 2)·tan(max slope), and only in such grooves (small area).
  const double tip_bound = 0.05 * std::tan(ms.max_slope_deg * 3.14159265358979 / 180);
  std::printf(
      "mill mode: fill %.3f mm (%.1f %% raised), slope %.1f deg; plan unreached %.4f; verify unreached %.4f "
      "mm "
      "at (%.2f, %.2f), %.3f mm2 over 0.01 mm (bound %.4f), scallop %.4f, deviation %.4f, gouge %.4f\n",
      ms.max_fill_mm, 100 * ms.raised_fraction, ms.max_slope_deg, plan.summary.unreached_mm, rep.unreached.mm,
      rep.unreached.x_mm, rep.unreached.y_mm, rep.unreached_area_mm2, tip_bound, plan.summary.scallop_mm,
      rep.deviation.mm, rep.gouge.mm);
  EXPECT_LE(rep.unreached.mm, tip_bound);
  std::printf("printer's design: %.4f mm unreachable\n", print_unreached);
  EXPECT_GT(print_unreached, rep.unreached.mm);
  EXPECT_LE(plan.summary.unreached_mm, po.reach_tol_mm);
  EXPECT_LT(rep.unreached_area_mm2, 0.01 * 24 * 24);
}

}  // namespace
}  // namespace appfab::cam
