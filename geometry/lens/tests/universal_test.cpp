#include "appfab/lens/universal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "appfab/core/error.h"
#include "appfab/lens/design.h"
#include "appfab/lens/example.h"
#include "appfab/lens/simulate.h"
#include "appfab/lens/texture.h"

namespace appfab::lens {
namespace {

LensSetup universal_setup() {
  LensSetup s;
  s.facets = 16;
  s.base_thickness_mm = 10;  // random darts tilt the facets: the 40 mm stock needs a thinner base
  s.search_fraction = 0.06;  // ±3 mm: each facet draws among its own patch's 2 × 2 sub-regions
  return s;
}

// §4.4.1, Fig. 4.7 right: every source pixel is covered by at most one facet's sub-region.
TEST(Universal, DartThrowingIsInjective) {
  const LensSetup s = universal_setup();
  UniversalOptions o;
  const UniversalMap m = throw_darts(s, 256, 256, {}, o);
  ASSERT_EQ(m.fpts.size(), 256u);
  std::set<int> regions(m.region.begin(), m.region.end());
  EXPECT_EQ(regions.size(), 256u);  // no sub-region twice
  const std::vector<long> h = coverage_histogram(s, 256, 256, m.fpts);
  ASSERT_EQ(h.size(), 2u);  // counts 0 and 1 only
  // Sub-regions of 100/32 mm are 8 source pixels: 256 facets × 64 pixels covered once.
  // (Cover counts of a wider window, where neighbours compete for sub-regions, below.)
  EXPECT_EQ(h[1], 256 * 64);
  EXPECT_EQ(h[0], 256 * 256 - 256 * 64);
  // A source-optimised lens of random circles reuses patches: counts above 1 (Fig. 4.7 left).
  DesignOptions d;
  d.matching.scales = {1.0};
  d.anneal = false;
  const ImageF src = random_circles(256, 300, 2);
  const DesignResult r = design_lens(s, src, picture(128), d);
  EXPECT_GT(coverage_histogram(s, 256, 256, r.chosen).size(), 2u);
  // A ±5 mm window: 4 × 4 candidates per facet, shared with its neighbours; still injective.
  LensSetup wide = s;
  wide.search_fraction = 0.1;
  const UniversalMap mw = throw_darts(wide, 256, 256, {}, o);
  const std::vector<long> hw = coverage_histogram(wide, 256, 256, mw.fpts);
  ASSERT_EQ(hw.size(), 2u);
  EXPECT_EQ(hw[1], 256 * 64);
  int moved = 0;  // facets looking beyond their own patch
  for (int f = 0; f < 256; ++f) {
    double xc, yc;
    facet_centre(wide, f % 16, f / 16, &xc, &yc);
    EXPECT_LE(std::abs(mw.fpts[f].qx_mm - xc), 5.0 + 1e-4);
    EXPECT_LE(std::abs(mw.fpts[f].qy_mm - yc), 5.0 + 1e-4);
    EXPECT_FLOAT_EQ(mw.fpts[f].scale, 0.5f);
    moved += std::abs(mw.fpts[f].qx_mm - xc) > 2 || std::abs(mw.fpts[f].qy_mm - yc) > 2;
  }
  EXPECT_GT(moved, 64);
}

TEST(Universal, DartsAreSeeded) {
  const LensSetup s = universal_setup();
  UniversalOptions o;
  const UniversalMap a = throw_darts(s, 256, 256, {}, o), b = throw_darts(s, 256, 256, {}, o);
  EXPECT_EQ(a.region, b.region);
  o.seed = 2;
  EXPECT_NE(throw_darts(s, 256, 256, {}, o).region, a.region);
}

// Fig. 4.10: a mask reserves a region that no facet looks at.
TEST(Universal, MaskReservesRegions) {
  LensSetup s = universal_setup();
  s.search_fraction = 0.16;  // the facets over the reserved region must reach past it
  ImageF mask(256, 256, 1, 0.0f);
  for (int r = 110; r < 140; ++r)
    for (int c = 100; c < 150; ++c) mask.at(c, r) = 1.0f;
  const UniversalMap m = throw_darts(s, 256, 256, mask, {});
  const std::vector<int> cov = patch_coverage(s, 256, 256, m.fpts);
  long covered = 0;
  for (int r = 0; r < 256; ++r)
    for (int c = 0; c < 256; ++c) {
      const int n = cov[static_cast<std::size_t>(r) * 256 + c];
      EXPECT_LE(n, 1);
      covered += n;
      if (mask.at(c, r) > 0.5f) {
        ASSERT_EQ(n, 0) << "masked pixel (" << c << ", " << r << ") is looked at";
      }
    }
  EXPECT_EQ(covered, 256 * 64);
}

TEST(Universal, MaskOfTheWrongSizeIsAnError) {
  const LensSetup s = universal_setup();
  try {
    throw_darts(s, 256, 256, ImageF(200, 256, 1), {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the mask is 200x256, the source is 256x256"), std::string::npos)
        << e.what();
  }
}

TEST(Universal, AnUnreachableFacetIsNamed) {
  LensSetup s = universal_setup();
  s.search_fraction = 0.01;  // ±0.5 mm: no sub-region centre within reach of most facets
  try {
    throw_darts(s, 256, 256, {}, {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no free sub-region within reach"), std::string::npos) << e.what();
  }
}

// §4.4.2 end to end: the simulated view of an in-painted source reproduces its target; one lens,
// two targets (an animation, Fig. 4.9), each source only for its own target.
TEST(Universal, InpaintedSourcesReproduceTheirTargets) {
  const LensSetup s = universal_setup();
  const UniversalLens lens = design_universal(s, 256, 256, {}, {});
  EXPECT_TRUE(lens.heights.converged);
  EXPECT_LE(lens.surface.max_z(), s.max_thickness_mm);
  const ImageF t1 = picture(128);
  ImageF t2 = random_circles(128, 60, 9);
  InpaintOptions io;
  const InpaintResult a = inpaint_source(lens, 256, 256, t1, {}, {}, {}, io);
  const InpaintResult b = inpaint_source(lens, 256, 256, t2, {}, {}, {}, io);
  SimulateOptions so;
  so.width_px = so.height_px = 128;
  const double pa = psnr_db(simulate_view(lens.surface, a.source, so).view, t1);
  const double pb = psnr_db(simulate_view(lens.surface, b.source, so).view, t2);
  const double cross = psnr_db(simulate_view(lens.surface, a.source, so).view, t2);
  std::printf("universal N=16: PSNR %.2f dB (panda), %.2f dB (circles), cross %.2f dB\n", pa, pb, cross);
  EXPECT_GT(pa, 21.0);
  EXPECT_GT(pb, 18.0);
  EXPECT_LT(cross, pb - 8.0);
  // Camouflage: unused sub-regions next to used ones are synthesised from the in-painted pixels,
  // so every such pixel holds a value some in-painted pixel has (non-parametric sampling copies).
  std::set<float> inpainted;
  long camo = 0;
  for (std::size_t p = 0; p < a.role.size(); ++p)
    if (a.role[p] == 1) inpainted.insert(a.source.data[p]);
  for (std::size_t p = 0; p < a.role.size(); ++p)
    if (a.role[p] == 3) {
      ++camo;
      ASSERT_TRUE(inpainted.count(a.source.data[p])) << p;
    }
  EXPECT_GT(camo, 256 * 256 / 2);
}

// Question/answer (Fig. 4.10): the reserved region keeps the question (the background), the view
// still shows the answer.
TEST(Universal, MaskedBackgroundIsKept) {
  LensSetup s = universal_setup();
  s.search_fraction = 0.1;  // facets over the question reach past it
  s.max_thickness_mm = 50;  // and tilt more
  ImageF mask(256, 256, 1, 0.0f), question(256, 256, 1, 0.25f);
  for (int r = 120; r < 136; ++r)
    for (int c = 120; c < 136; ++c)
      mask.at(c, r) = 1.0f, question.at(c, r) = (c / 4 + r / 4) % 2 ? 0.0f : 1.0f;
  const UniversalLens lens = design_universal(s, 256, 256, mask, {});
  const ImageF answer = picture(128);
  const InpaintResult a = inpaint_source(lens, 256, 256, answer, question, mask, {}, {});
  for (int r = 120; r < 136; ++r)
    for (int c = 120; c < 136; ++c) ASSERT_EQ(a.source.at(c, r), question.at(c, r));
  SimulateOptions so;
  so.width_px = so.height_px = 128;
  const double p = psnr_db(simulate_view(lens.surface, a.source, so).view, answer);
  std::printf("question/answer N=16: PSNR %.2f dB\n", p);
  EXPECT_GT(p, 20.0);
  EXPECT_THROW(inpaint_source(lens, 256, 256, answer, ImageF(128, 128, 1), mask, {}, {}), Error);
}

// Efros–Leung synthesis of a hole in a periodic texture continues the period exactly.
TEST(Texture, HoleInAPeriodicTextureIsRestored) {
  ImageF truth(64, 64, 1);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      truth.at(x, y) = static_cast<float>(((x % 8) * 3 + (y % 6) * 5) % 11) / 10.0f;
  ImageF img = truth;
  std::vector<std::uint8_t> fill(64 * 64, 0), valid(64 * 64, 1);
  for (int y = 20; y < 44; ++y)
    for (int x = 16; x < 40; ++x) {
      fill[y * 64 + x] = 1;
      valid[y * 64 + x] = 0;
      img.at(x, y) = 0.5f;
    }
  const ImageF snapshot = img;
  ImageF fast = img;
  TextureOptions exact;
  exact.exhaustive = true;  // Efros & Leung's full search
  synthesize_texture(&img, fill, snapshot, valid, true, exact);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) ASSERT_EQ(img.at(x, y), truth.at(x, y)) << x << ", " << y;
  // The coherent candidate set (the default) continues the period for most of the hole.
  synthesize_texture(&fast, fill, snapshot, valid, true, {});
  long same = 0;
  for (int y = 20; y < 44; ++y)
    for (int x = 16; x < 40; ++x) same += fast.at(x, y) == truth.at(x, y);
  std::printf("coherent synthesis: %ld of 576 hole pixels exact\n", same);
  EXPECT_GT(same, 576 / 2);
}

}  // namespace
}  // namespace appfab::lens
