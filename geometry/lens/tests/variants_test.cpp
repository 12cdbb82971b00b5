// Variants of the source-optimised lens (§4.3.6), colour and the thickness budget, on synthetic
// images whose answer is known: every target is a source shifted by one source pixel, so the ideal
// lens sends every facet one pixel along x, whatever the rotation, pairing or channel.
#include "appfab/lens/variants.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/lens/example.h"

namespace appfab::lens {
namespace {

constexpr int kSrc = 160, kTgt = 128, kMargin = 16;  // 125 mm of source under a 100 mm lens

LensSetup small_setup(int microfacets = 3) {
  LensSetup s;
  s.facets = 16;
  s.microfacets = microfacets;
  s.source_width_mm = 125;  // one source pixel = one target pixel = 0.78125 mm
  return s;
}

// The 128² window of `src` (any channels) one pixel right of its centre.
ImageF shifted(const ImageF& src) {
  ImageF t(kTgt, kTgt, src.channels);
  for (int r = 0; r < kTgt; ++r)
    for (int c = 0; c < kTgt; ++c)
      for (int k = 0; k < src.channels; ++k) t.at(c, r, k) = src.at(c + kMargin + 1, r + kMargin, k);
  return t;
}

VariantOptions fast() {
  VariantOptions o;
  o.design.matching.scales = {1.0};
  o.design.anneal = false;
  return o;
}

TEST(Variants, RotateSourceTurnsCounterClockwise) {
  ImageF a(3, 3, 1);
  for (int k = 0; k < 9; ++k) a.data[k] = static_cast<float>(k);
  // Seen from above (row 0 at the top), a quarter turn counter-clockwise takes the top-right corner
  // (2, 0) to the top left and the top-left corner to the bottom left.
  const ImageF r90 = rotate_source(a, 90);
  EXPECT_EQ(r90.at(0, 0), a.at(2, 0));
  EXPECT_EQ(r90.at(0, 2), a.at(0, 0));
  EXPECT_EQ(rotate_source(r90, 270).data, a.data);
  EXPECT_EQ(rotate_source(rotate_source(a, 180), 180).data, a.data);
  EXPECT_EQ(rotate_source(rotate_source(a, 90), 90).data, rotate_source(a, 180).data);
  EXPECT_THROW(rotate_source(a, 45), Error);
  EXPECT_THROW(rotate_source(ImageF(4, 3, 1), 90), Error);
}

// Colour PSNR: the MSE over all channels; SSIM: the mean of the channels' (each Wang et al. 2004's
// closed form for constant images, (2·μa·μb + C1)/(μa² + μb² + C1), C1 = 0.01²).
TEST(Variants, ColourPsnrAndSsimOfKnownImages) {
  ImageF a(16, 16, 3, 0.5f), b(16, 16, 3);
  const float offset[3] = {0.1f, 0.2f, 0.3f};
  for (std::size_t k = 0; k < b.data.size(); ++k) b.data[k] = 0.5f + offset[k % 3];
  const double mse = (0.01 + 0.04 + 0.09) / 3;
  EXPECT_NEAR(image_psnr_db(a, b), -10 * std::log10(mse), 1e-4);
  double expected = 0;
  for (float o : offset) expected += (2 * 0.5 * (0.5 + o) + 1e-4) / (0.25 + (0.5 + o) * (0.5 + o) + 1e-4) / 3;
  EXPECT_NEAR(image_ssim(a, b), expected, 1e-5);
  EXPECT_THROW(image_psnr_db(a, ImageF(16, 16, 1)), Error);
}

// Fig. 3.2: one lens, the source turned by 0/90/180/270°, four targets.
TEST(Variants, RotationLensShowsFourShiftedTargets) {
  const LensSetup s = small_setup();
  const ImageF src = random_circles(kSrc, 220, 11);
  std::vector<ImageF> targets;
  std::vector<LensView> views;
  for (int k = 0; k < 4; ++k) {
    targets.push_back(shifted(rotate_source(src, 90 * k)));
    LensView v;
    v.rotation_deg = 90 * k;
    v.target = k;
    views.push_back(v);
  }
  const VariantResult r = design_variant_lens(s, {src}, targets, views, fast());
  ASSERT_EQ(r.views.size(), 4u);
  for (const ViewResult& v : r.views) EXPECT_GE(v.psnr_db, 20.0) << v.view.rotation_deg;
}

// Four unrelated targets (no lens shows all four exactly): the rotation lens shows each turned
// target better than a lens made for the unturned view alone.
TEST(Variants, RotationMatchingServesEveryTurn) {
  const LensSetup s = small_setup();
  const ImageF src = random_circles(kSrc, 220, 11);
  std::vector<ImageF> targets = {picture(kTgt)};
  for (int k = 1; k < 4; ++k) targets.push_back(random_circles(kTgt, 60, 50 + k));
  std::vector<LensView> views(4);
  for (int k = 0; k < 4; ++k) views[k].rotation_deg = 90 * k, views[k].target = k;
  const VariantResult r = design_variant_lens(s, {src}, targets, views, fast());
  const VariantResult one = design_variant_lens(s, {src}, {targets[0]}, {views[0]}, fast());
  SimulateOptions so;
  so.width_px = so.height_px = kTgt;
  for (int k = 1; k < 4; ++k) {
    const double turned = psnr_db(simulate_lens_view(one.design.surface, views[k], src, so).view, targets[k]);
    EXPECT_GT(r.views[k].psnr_db, turned + 1.0) << 90 * k;
  }
}

// Fig. B.1: one lens (16 × 16 facets, 11 × 11 micro-facets), four sources, four targets.
TEST(Variants, FourPairingsLikeFigB1) {
  const LensSetup s = small_setup(11);
  std::vector<ImageF> sources, targets;
  std::vector<LensView> views;
  for (int k = 0; k < 4; ++k) {
    sources.push_back(random_circles(kSrc, 220, 21 + k));
    targets.push_back(shifted(sources.back()));
    LensView v;
    v.source = v.target = k;
    views.push_back(v);
  }
  const VariantResult r = design_variant_lens(s, sources, targets, views, fast());
  for (const ViewResult& v : r.views) EXPECT_GE(v.psnr_db, 20.0) << v.view.source;
  EXPECT_EQ(r.design.match.targets.size(), 4u);  // one matching, M summed over the four pairs
}

TEST(Variants, ColourLensEndToEnd) {
  const LensSetup s = small_setup();
  ImageF src(kSrc, kSrc, 3);
  for (int k = 0; k < 3; ++k) {
    const ImageF c = random_circles(kSrc, 220, 31 + k);
    for (int i = 0; i < kSrc * kSrc; ++i) src.data[static_cast<std::size_t>(i) * 3 + k] = c.data[i];
  }
  const ImageF tgt = shifted(src);
  LensView v;
  const VariantResult r = design_variant_lens(s, {src}, {tgt}, {v}, fast());
  EXPECT_EQ(r.views[0].image.channels, 3);
  EXPECT_GE(r.views[0].psnr_db, 20.0);
  for (int k = 0; k < 3; ++k)
    EXPECT_GE(psnr_db(channel_plane(r.views[0].image, k), channel_plane(r.views[0].target, k)), 18.0) << k;
  // The same lens seen through a gray copy of one channel is that channel's view.
  SimulateOptions so;
  so.width_px = so.height_px = kTgt;
  const ImageF gray_view = simulate_lens_view(r.design.surface, v, channel_plane(src, 1), so).view;
  EXPECT_EQ(gray_view.data, channel_plane(r.views[0].image, 1).data);
}

// Fig. 4.14: eyes around the central one all shown the same target widen the zone where it is seen.
TEST(Variants, MultiViewLensWidensTheViewingZone) {
  const LensSetup s = small_setup();
  const ImageF src = random_circles(kSrc, 220, 11);
  const ImageF tgt = shifted(src);
  LensView centre, side = centre;
  side.eye_dx_mm = 60;  // 8.5° off the axis: a ~1.6 mm (2 px) walk of the patches at 20 mm depth
  const VariantResult one = design_variant_lens(s, {src}, {tgt}, {centre}, fast());
  SimulateOptions so;
  so.width_px = so.height_px = kTgt;
  const double one_side = psnr_db(simulate_lens_view(one.design.surface, side, src, so).view, tgt);
  const VariantResult two = design_variant_lens(s, {src}, {tgt}, {centre, side}, fast());
  ASSERT_EQ(two.views.size(), 2u);
  const double one_worst = std::min(one.views[0].psnr_db, one_side);
  const double two_worst = std::min(two.views[0].psnr_db, two.views[1].psnr_db);
  EXPECT_GT(two_worst, one_worst + 1.0) << "single-view lens: " << one.views[0].psnr_db << " / " << one_side;
  // The outer loop kept a round that did not lose to the first.
  ASSERT_GE(two.round_mean_psnr_db.size(), 1u);
  EXPECT_GE(two.round_mean_psnr_db[static_cast<std::size_t>(two.rounds_kept - 1)], two.round_mean_psnr_db[0]);
}

TEST(Variants, CircularCrossLayoutHasNineEyesOnTwoCones) {
  LensSetup s;
  const auto v = circular_cross_views(s, 1.15);
  ASSERT_EQ(v.size(), 9u);
  EXPECT_EQ(v[0].eye_dx_mm, 0.0);
  const double r_inner = std::hypot(v[1].eye_dx_mm, v[1].eye_dy_mm),
               r_outer = std::hypot(v[2].eye_dx_mm, v[2].eye_dy_mm);
  // The inner cone's apex angle at the lens centre is 1.15°: tan(0.575°)·400 mm = 4.01 mm.
  EXPECT_NEAR(2 * std::atan(r_inner / s.eye_mm) * 180 / 3.14159265358979, 1.15, 1e-9);
  EXPECT_NEAR(r_inner, 4.0144, 1e-3);
  EXPECT_GT(r_outer, 1.9 * r_inner);
}

TEST(Variants, BadInputsNameTheProblem) {
  const LensSetup s = small_setup();
  const ImageF src = random_circles(kSrc, 220, 11), tgt = shifted(src);
  auto message = [&](const std::vector<ImageF>& sources, const std::vector<ImageF>& targets,
                     const std::vector<LensView>& views) {
    try {
      design_variant_lens(s, sources, targets, views, fast());
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  LensView v0, v1;
  v1.source = v1.target = 1;
  EXPECT_NE(
      message({src, random_circles(150, 100, 2)}, {tgt, tgt}, {v0, v1}).find("source 1: 150x150 differs"),
      std::string::npos);
  EXPECT_NE(message({src, src}, {tgt, ImageF(64, 64, 1)}, {v0, v1}).find("target 1: 64x64 differs"),
            std::string::npos);
  // More targets than views (rotations or eyes).
  EXPECT_NE(message({src}, {tgt, tgt}, {v0}).find("target 1: no view shows it (2 targets for 1 views)"),
            std::string::npos);
  LensView low;
  low.eye_mm = 30;  // below the top of a 40 mm lens
  EXPECT_NE(message({src}, {tgt}, {low}).find("view 0 eye_mm = 30: must be above the lens"),
            std::string::npos);
  LensView turned;
  turned.rotation_deg = 90;
  EXPECT_NE(message({random_circles(160, 100, 2)}, {tgt}, {turned}).find("no error"), std::string::npos);
  ImageF wide(170, 160, 1);
  EXPECT_NE(message({wide}, {tgt}, {turned}).find("must be square"), std::string::npos);
  LensView odd;
  odd.rotation_deg = 45;
  EXPECT_NE(message({src}, {tgt}, {odd}).find("rotation_deg = 45"), std::string::npos);
  EXPECT_NE(message({src}, {ImageF(kTgt, kTgt, 3)}, {v0}).find("gray and colour"), std::string::npos);
}

// The thickness budget on random pairs: the designer fits max_thickness_mm by itself (lowering the
// base, then narrowing the window) or says why not and what budget would work.
TEST(Variants, ThicknessBudgetMetOrExplained) {
  LensSetup s = small_setup();
  s.max_thickness_mm = 27.0;  // a tight budget: these pairs need ~30 mm at the default 20 mm base
  int fitted_by_giving_up = 0, narrowed = 0;
  for (int seed = 1; seed <= 3; ++seed) {
    const ImageF src = random_circles(kSrc, 120, 40 + seed);
    const ImageF tgt = picture(kTgt);
    VariantOptions o = fast();
    o.design.thickness.automatic = false;
    bool too_thick = false;
    try {
      design_variant_lens(s, {src}, {tgt}, {LensView{}}, o);
    } catch (const Error& e) {
      too_thick = std::string(e.what()).find("the lens needs") != std::string::npos;
    }
    o.design.thickness.automatic = true;
    VariantResult r;
    try {
      r = design_variant_lens(s, {src}, {tgt}, {LensView{}}, o);
    } catch (const Error& e) {
      ADD_FAILURE() << seed << ": " << e.what();
      continue;
    }
    EXPECT_LE(r.design.surface.max_z(), s.max_thickness_mm + 1e-6) << seed;
    EXPECT_NEAR(r.design.surface.min_z(), r.design.thickness.base_thickness_mm, 1e-3) << seed;
    if (too_thick) {
      ++fitted_by_giving_up;
      EXPECT_FALSE(r.design.thickness.gave_up.empty()) << seed;
      EXPECT_GT(r.design.thickness.needed_first_mm, s.max_thickness_mm) << seed;
      EXPECT_LT(r.design.setup.base_thickness_mm, s.base_thickness_mm) << seed;
      if (r.design.setup.search_fraction < s.search_fraction) ++narrowed;
    }
  }
  EXPECT_GE(fitted_by_giving_up, 1);
  EXPECT_GE(narrowed, 1);  // the base alone was not enough for some pair: the window narrowed too
}

TEST(Variants, ThicknessBudgetThatCannotBeMetNamesTheSmallestThatWorks) {
  LensSetup s = small_setup();
  s.max_thickness_mm = 21.0;
  const ImageF src = random_circles(kSrc, 120, 41), tgt = picture(kTgt);
  VariantOptions o = fast();
  o.design.thickness.min_base_mm = s.base_thickness_mm;  // the base may not go down here
  o.design.thickness.max_attempts = 4;
  std::string msg;
  try {
    design_variant_lens(s, {src}, {tgt}, {LensView{}}, o);
  } catch (const Error& e) {
    msg = e.what();
  }
  ASSERT_NE(msg.find("max_thickness_mm = 21.00: the lens needs"), std::string::npos) << msg;
  double budget = 0, base = 0, fraction = 0;
  const auto at = msg.find("the smallest budget that works: ");
  ASSERT_NE(at, std::string::npos) << msg;
  ASSERT_EQ(std::sscanf(msg.c_str() + at,
                        "the smallest budget that works: max_thickness_mm = %lf with "
                        "base_thickness_mm = %lf, search_fraction = %lf",
                        &budget, &base, &fraction),
            3)
      << msg;
  // That budget, with that base and window, is met by the first design.
  s.max_thickness_mm = budget;
  s.base_thickness_mm = base;
  s.search_fraction = fraction;
  const VariantResult r = design_variant_lens(s, {src}, {tgt}, {LensView{}}, o);
  EXPECT_EQ(r.design.thickness.attempts, 1);
  EXPECT_LE(r.design.surface.max_z(), budget);
}

}  // namespace
}  // namespace appfab::lens
