// A designed lens through the CAM: design a small source-optimised lens (lens/design.h; also in the
// mill-aware mode, lens/mill_mode.h),
// write its lens.json + EXR, plan roughing + V-bit finishing from the lens.json, and verify the
// RML-1 file independently.
#include <gtest/gtest.h>

#include "appfab/io/heightmap.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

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

// A 24 mm lens of 8 × 8 facets (3 × 3 micro-facets) over 30 mm of random circles: small enough to
// plan and verify in seconds.
lens::LensSetup small_lens_setup() {
  lens::LensSetup setup;
  setup.lens_mm = 24;
  setup.facets = 8;
  setup.microfacets = 3;
  setup.base_thickness_mm = 6;
  setup.max_thickness_mm = 12;
  setup.source_width_mm = 30;
  return setup;
}

TEST(LensToCam, MilledLensHasNoGougeAndNoEnvelopeViolation) {
  const lens::LensSetup setup = small_lens_setup();
  const ImageF source = lens::random_circles(80, 60, 5);
  ImageF target(64, 64, 1);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) target.at(c, r) = source.at(c + 8 + 1, r + 8);
  lens::DesignOptions o;
  o.matching.scales = {1.0};
  o.anneal = false;
  const lens::DesignResult d = lens::design_lens(setup, source, target, o);
  const std::string dir = testing::temp_dir("lens");
  lens::write_lens_files(dir, setup, d.chosen, d.surface, &d);

  const Surface s = load_surface(dir + "/lens.json", 0.05, 0.1);
  EXPECT_NEAR(s.map.pixel_mm, 0.1, 1e-12);
  // A coarse map is refined with its samples as triangle vertices: the refined map spans the sample
  // centres plus one fine pixel.
  const HeightMap coarse = read_heightmap(dir + "/heightmap.exr");
  EXPECT_NEAR(coarse.width_mm(), 24, 1e-9);
  EXPECT_NEAR(s.map.width_mm(), (coarse.nx - 1) * coarse.pixel_mm + 0.1, 1e-9);
  const Machine egx = load_machine("roland-egx600");
  PlanOptions po =
      testing::rough_finish_options("vbit:30:0.1:2", "flat:3", 0.3, 34, setup.max_thickness_mm + 1, 0.01);
  po.stepdown_mm = 2.5;
  po.reach_tol_mm = 0.2;  // the micro-facets' concave creases are finer than the V-bit's 0.1 mm tip
  const Plan plan = plan_toolpath(s.map, egx, po);
  write_plan(plan, dir + "/lens.rml", Language::kRml1);
  const VerifyReport rep = verify_toolpath(dir + "/lens.rml", egx, {"flat:3", "vbit:30:0.1:2"}, s.map);
  EXPECT_TRUE(rep.ok()) << (rep.violations.empty() ? "" : rep.violations[0].message);
  EXPECT_LT(rep.gouge.mm, 0.01);
  // Material left: the scallop plus what the tool cannot reach, never more.
  EXPECT_LE(rep.deviation.mm, plan.summary.scallop_mm + plan.summary.unreached_mm + 0.05);
  EXPECT_GT(rep.deviation.mm, 0.5 * plan.summary.scallop_mm);
  std::printf(
      "lens %dx%d at %.2f mm: scallop %.4f, unreached %.4f, verifier max %.4f at (%.2f, %.2f) rms %.4f gouge "
      "%.4f\n",
      s.map.nx, s.map.ny, s.map.pixel_mm, plan.summary.scallop_mm, plan.summary.unreached_mm,
      rep.deviation.mm, rep.deviation.x_mm, rep.deviation.y_mm, rep.rms_deviation_mm, rep.gouge.mm);
}

// The mill-aware design mode (lens/mill_mode.h): the small lens designed for the 30-degree V-bit is
// planned with the planner's default reach tolerance and verified independently; the same lens
// designed for the printer is refused by that tolerance.
TEST(MillMode, VBitReachesTheWholeMillDesignedLens) {
  const lens::LensSetup setup = small_lens_setup();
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
