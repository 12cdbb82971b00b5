#include "appfab/lens/mill_mode.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "appfab/core/error.h"

namespace appfab::lens {
namespace {

LensSurface regular(int n, int q) {
  LensSetup s;
  s.lens_mm = 20;
  s.facets = n;
  s.microfacets = 2;
  return LensSurface(s, 0.0f, q, 1.0 / q);
}

// A 3 mm vertical step between two halves becomes a ramp at the design cone's slope on the low side;
// the high side and everything away from the step stay as designed; a second opening changes nothing.
TEST(MillMode, StepBecomesARampTheVBitCuts) {
  LensSurface s = regular(4, 50);  // 200 samples, pitch 0.1 mm
  for (int b = 0; b < s.samples; ++b)
    for (int a = 0; a < s.samples; ++a) s.z(a, b) = a < 100 ? 23.0f : 20.0f + 0.01f * b;
  MillOptions o;
  MillSummary sum;
  const LensSurface m = mill_surface(s, o, &sum);
  const double slope = 1 / std::tan(o.design_half_angle_deg() * std::numbers::pi / 180);
  for (int b = 0; b < s.samples; ++b)
    for (int a = 0; a < s.samples; ++a) {
      ASSERT_GE(m.z(a, b), s.z(a, b) - 1e-6);
      if (a < 100) {
        ASSERT_NEAR(m.z(a, b), 23.0f, 1e-5);
      }
    }
  // The ramp's foot: 3 mm / slope from the step (plus the design flat's radius).
  const int b = 100;
  for (int a = 100; a < 200; ++a) {
    // The flank through the last high sample's top (the flat's dilation and erosion cancel on a ramp).
    const double ramp = 23.0 - slope * (a - 99) * 0.1;
    // Beyond the ramp the flat tip rests on the low side's 0.1 mm/mm slope (along y) with its rim:
    // it stays up to its radius × that slope (0.01 mm) above the design.
    EXPECT_GE(m.z(a, b), std::max<double>(ramp, s.z(a, b)) - 1e-4) << a;
    EXPECT_LE(m.z(a, b), std::max<double>(ramp, s.z(a, b) + 0.1 * 0.1) + 1e-4) << a;
  }
  EXPECT_NEAR(sum.max_fill_mm, 3.0 - slope * 0.1, 1e-4);  // at the foot of the step, row 0
  EXPECT_LE(sum.max_slope_deg, o.max_slope_deg() + 0.5);
  MillSummary again;
  const LensSurface m2 = mill_surface(m, o, &again);
  EXPECT_LT(again.max_fill_mm, 1e-5);  // an opening is idempotent
  for (std::size_t k = 0; k < m.z_mm.size(); ++k) ASSERT_NEAR(m2.z_mm[k], m.z_mm[k], 1e-5);
}

// A V-groove narrower than the design flat is filled to it; a gentle surface is left alone.
TEST(MillMode, NarrowGrooveIsFilledGentleSurfaceKept) {
  LensSurface s = regular(2, 60);  // 120 samples, pitch 1/6 mm
  for (int b = 0; b < s.samples; ++b)
    for (int a = 0; a < s.samples; ++a) s.z(a, b) = 20.0f + 0.05f * a + 0.02f * b;
  MillSummary sum;
  EXPECT_EQ(mill_surface(s, {}, &sum).z_mm, s.z_mm);
  EXPECT_EQ(sum.max_fill_mm, 0.0);
  s.z(60, 50) -= 2.0f;  // a one-sample pit
  const LensSurface m = mill_surface(s, {}, &sum);
  // The cone reaches s·pitch down into a one-sample pit: it is filled to that depth below the plane.
  const double slope = 1 / std::tan(MillOptions{}.design_half_angle_deg() * std::numbers::pi / 180),
               pitch = 1.0 / 6;
  EXPECT_GT(sum.max_fill_mm, 2.0 - slope * pitch - 0.05);
  EXPECT_GE(m.z(60, 50), 20.0f + 0.05f * 60 + 0.02f * 50 - slope * pitch - 1e-4);
  EXPECT_LT(m.z(60, 50), 20.0f + 0.05f * 60 + 0.02f * 50);
}

TEST(MillMode, IrregularSurfaceIsRefused) {
  LensSetup s;
  const LensSurface irregular(s, 20.0f, 11);  // the printer's 2 % transition strips
  EXPECT_THROW(mill_surface(irregular, {}, nullptr), Error);
  MillOptions o;
  o.tool_angle_deg = 200;
  EXPECT_THROW(o.validate(), Error);
  EXPECT_EQ(mill_samples_per_facet(s, {}), 63);  // 100 mm / 32 facets / 0.05 mm
}

}  // namespace
}  // namespace appfab::lens
