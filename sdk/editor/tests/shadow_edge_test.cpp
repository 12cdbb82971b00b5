// Shadow-edge previews (§3.7.3): the far lit side is the slab's ρ colour, the far dark side goes to
// 0, the edge is half-way, and the image has the requested physical scale.
#include "appfab/editor/shadow_edge.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "appfab/core/error.h"
#include "appfab/editor/colour_variations.h"
#include "appfab/io/png.h"
#include "appfab/recipe/color.h"
#include "test_recipes.h"

namespace appfab::editor {
namespace {

struct Fixture {
  fit::PigmentSet set = fit::table_a3_pigments();
  fit::ForwardModel model;
  recipe::RecipeColorModel colour = recipe::RecipeColorModel::with_defaults(set, model, "D65");
  Slab slab = slab_from_mix(set, model,
                            full_concentrations(set, fractions_of(set, testing::six_pigment_recipe())), 10.0);
};

TEST(ShadowEdge, ShapeIsOneLitHalfAtTheEdgeAndZeroDark) {
  Fixture f;
  for (const SlabBand& b : f.slab.bands) {
    EXPECT_NEAR(edge_shape(b, f.slab.eta, f.slab.thickness_mm, 0.0), 0.5, 1e-12);
    EXPECT_NEAR(edge_shape(b, f.slab.eta, f.slab.thickness_mm, -50.0), 1.0, 1e-9);
    EXPECT_LT(edge_shape(b, f.slab.eta, f.slab.thickness_mm, 50.0), 1e-9);
    // Monotone across the edge, and symmetric: S(−x) = 1 − S(x).
    double prev = 1.0;
    for (double x = -5; x <= 5; x += 0.25) {
      const double s = edge_shape(b, f.slab.eta, f.slab.thickness_mm, x);
      EXPECT_LE(s, prev + 1e-15);
      prev = s;
      EXPECT_NEAR(s + edge_shape(b, f.slab.eta, f.slab.thickness_mm, -x), 1.0, 1e-12);
    }
  }
}

// Known truth: the edge response is the line-spread function's cumulative. Integrate R_d(r) along
// the edge numerically (optics::qd_profile) and then across the lit half-plane, and compare.
TEST(ShadowEdge, EqualsTheIntegratedProfile) {
  Fixture f;
  const SlabBand& b = f.slab.bands[1];
  const double dy = 0.01, dx = 0.02, r_max = 20.0;
  std::vector<double> ys;
  for (double y = 0; y <= r_max; y += dy) ys.push_back(y);
  const auto lsf = [&](double x) {  // ∫ R(√(x² + y²)) dy, trapezoid
    std::vector<double> r(ys.size());
    for (std::size_t i = 0; i < ys.size(); ++i) r[i] = std::hypot(x, ys[i]);
    const std::vector<double> p = optics::qd_profile(b.albedo, b.sigma_t_per_mm, f.slab.eta, 10.0, r);
    double s = 0;
    for (std::size_t i = 0; i + 1 < p.size(); ++i) s += 0.5 * (p[i] + p[i + 1]) * dy;
    return 2 * s;
  };
  const double x0 = 1.0;
  std::vector<double> l;
  for (double x = 0; x <= r_max; x += dx) l.push_back(lsf(x));
  double leak = 0, total = 0;  // cumulative from x0 outwards (dark side), and over all x
  for (std::size_t i = 0; i + 1 < l.size(); ++i) {
    const double v = 0.5 * (l[i] + l[i + 1]) * dx;
    total += 2 * v;
    if (i * dx >= x0 - 1e-12) leak += v;
  }
  EXPECT_NEAR(edge_shape(b, f.slab.eta, 10.0, x0), leak / total, 2e-3);
}

TEST(ShadowEdge, ImageFarLitSideIsTheSlabColourAndDarkSideGoesToZero) {
  Fixture f;
  EdgeOptions o;
  o.width_px = 256;
  o.height_px = 32;
  o.mm_per_px = 0.2;  // 51.2 mm across: both ends are far from the edge
  const EdgeImage img = render_shadow_edge(f.slab, f.colour.colorimeter(), o);
  ASSERT_EQ(img.rgb.width, 256);
  ASSERT_EQ(img.rgb.height, 32);
  EXPECT_EQ(img.mm_per_px, 0.2);
  EXPECT_NEAR(img.x_mm[128] - img.x_mm[127], 0.2, 1e-12);
  EXPECT_NEAR(img.x_mm[128], 0.1, 1e-12);
  const std::vector<double> rho = f.slab.rho();
  for (std::size_t b = 0; b < rho.size(); ++b) {
    EXPECT_NEAR(img.band_values[0][b], rho[b], 1e-6 * rho[b]);
    EXPECT_LT(img.band_values[255][b], 1e-6 * rho[b]);
  }
  const color::SrgbColour lit = f.colour.colorimeter().srgb(rho);
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_EQ(img.rgb.at(0, 0, ch), lit.rgb8[static_cast<std::size_t>(ch)]);
    EXPECT_EQ(img.rgb.at(0, 31, ch), lit.rgb8[static_cast<std::size_t>(ch)]);
  }
  // Lit to dark, the luminance falls monotonically (rows identical).
  auto luma = [&](int x) { return img.rgb.at(x, 5, 0) + img.rgb.at(x, 5, 1) + img.rgb.at(x, 5, 2); };
  for (int x = 1; x < 256; ++x) EXPECT_LE(luma(x), luma(x - 1) + 1);
  EXPECT_LT(luma(255), luma(0) / 4);
}

TEST(ShadowEdge, SideBySideAndPng) {
  Fixture f;
  EdgeOptions o;
  o.width_px = 40;
  o.height_px = 20;
  Slab other = f.slab;
  for (auto& b : other.bands) b.rho *= 0.5;
  const SideBySide sb = render_side_by_side(f.slab, other, f.colour.colorimeter(), o, 3);
  ASSERT_EQ(sb.rgb.width, 83);
  EXPECT_EQ(sb.rgb.at(0, 0, 0), sb.target.rgb.at(0, 0, 0));
  EXPECT_EQ(sb.rgb.at(43, 7, 1), sb.replica.rgb.at(0, 7, 1));
  EXPECT_EQ(sb.rgb.at(41, 3, 2), 128);
  const std::string path =
      (std::filesystem::temp_directory_path() / "appfab_editor_side_by_side.png").string();
  write_png(path, sb.rgb);
  const ImageF back = read_png(path);
  std::filesystem::remove(path);
  ASSERT_EQ(back.width, 83);
  EXPECT_EQ(static_cast<int>(std::lround(back.at(43, 7, 1) * 255)), sb.replica.rgb.at(0, 7, 1));
  o.mm_per_px = 0;
  EXPECT_THROW(render_shadow_edge(f.slab, f.colour.colorimeter(), o), Error);
}

}  // namespace
}  // namespace appfab::editor
