// A designed lens through the CAM: design a small source-optimised lens (lens/design.h),
// write its lens.json + EXR, plan roughing + V-bit finishing from the lens.json, and verify the
// RML-1 file independently.
#include <gtest/gtest.h>

#include "appfab/io/heightmap.h"

#include <filesystem>

#include "appfab/cam/post.h"
#include "appfab/cam/surface.h"
#include "appfab/cam/toolpath.h"
#include "appfab/cam/verify.h"
#include "appfab/lens/design.h"
#include "appfab/lens/example.h"
#include "synthetic.h"

namespace appfab::cam {
namespace {

TEST(LensToCam, MilledLensHasNoGougeAndNoEnvelopeViolation) {
  lens::LensSetup setup;
  setup.lens_mm = 24;
  setup.facets = 8;
  setup.microfacets = 3;
  setup.base_thickness_mm = 6;
  setup.max_thickness_mm = 12;
  setup.source_width_mm = 30;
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

}  // namespace
}  // namespace appfab::cam
