// Scene export (appfab/scene/export.h): the material a recipe gives, the options' checks and the
// values the writers put in the scene. The renderers' own parsing is checked by
// tests/python/test_export.py (xml.etree and a pbrt tokenizer) together with the transport check.
#include "appfab/scene/export.h"

#include <gtest/gtest.h>

#include <cstring>

#include "appfab/core/error.h"

namespace appfab::scene {
namespace {

SceneMaterial two_band() {
  SceneMaterial m;
  m.name = "test";
  m.eta = 1.41;
  m.thickness_mm = 5;
  m.bands = {{450, 4.0, 1.0}, {650, 9.0, 1.0}};  // sigma_t 5 and 10 per mm
  return m;
}

TEST(SceneExport, RecipeMaterialIsTheMixOfEq313) {
  const fit::PigmentSet p = fit::table_a3_pigments();
  recipe::Recipe r;
  r.name = "mix";
  r.thickness_mm = 3;
  r.concentrations = {{p.components[1], 0.01}};
  const SceneMaterial m = material_from_recipe(r, p, 1.45);
  const std::vector<double> c = p.concentration_vector(r.concentrations);
  ASSERT_EQ(m.bands.size(), p.num_bands());
  for (std::size_t b = 0; b < p.num_bands(); ++b) {
    EXPECT_EQ(m.bands[b].centre_nm, p.band_centres_nm[b]);
    EXPECT_DOUBLE_EQ(m.bands[b].sigma_s_per_mm, p.mix(c, b).sigma_s_per_mm);
    EXPECT_DOUBLE_EQ(m.bands[b].sigma_a_per_mm, p.mix(c, b).sigma_a_per_mm);
  }
  EXPECT_EQ(m.eta, 1.45);
  EXPECT_EQ(m.thickness_mm, 3);
}

TEST(SceneExport, MitsubaNormalisesSigmaTAndStatesTheScale) {
  ExportOptions o;
  o.scene_unit_mm = 10;  // 1 scene unit = 1 cm
  const std::string xml = mitsuba3_xml(two_band(), o);
  EXPECT_NE(xml.find("<spectrum name=\"sigma_t\" value=\"360:0.5, 450:0.5, 650:1, 830:1\"/>"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<spectrum name=\"albedo\" value=\"360:0.8, 450:0.8, 650:0.9, 830:0.9\"/>"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<float name=\"scale\" value=\"100\"/>"), std::string::npos);  // 10 /mm * 10 mm
  EXPECT_NE(xml.find("<float name=\"int_ior\" value=\"1.41\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<scale x=\"5\" y=\"5\" z=\"0.25\"/>"), std::string::npos);  // 100 mm, 5 mm in cm
}

TEST(SceneExport, RgbSamplesTheBandsLinearlyInWavelength) {
  ExportOptions o;
  o.colour = ExportOptions::Colour::kRgb;
  const std::string xml = mitsuba3_xml(two_band(), o);
  // sigma_t at 610 / 550 / 465 nm: 9, 7.5, 5.375; normalised by 9.
  EXPECT_NE(xml.find("<rgb name=\"sigma_t\" value=\"1, 0.8333333333333334, 0.5972222222222222\"/>"),
            std::string::npos)
      << xml;
  EXPECT_DOUBLE_EQ(interpolate_bands({450, 650}, {5, 10}, 465), 5.375);
  EXPECT_DOUBLE_EQ(interpolate_bands({450, 650}, {5, 10}, 400), 5);  // clamped
  const std::string pbrt = pbrt_v4_scene(two_band(), o);
  EXPECT_NE(pbrt.find("\"rgb sigma_s\" [ 8 6.5 4.375 ]"), std::string::npos) << pbrt;
}

TEST(SceneExport, AMeshIsPlacedWhereTheSlabIs) {
  // One triangle 10 mm above the floor, centred at (5, 5): moved to the origin, top at z = 0.
  const SceneMesh mesh{{{0, 0, 10}, {10, 0, 10}, {0, 10, 8}}, {{0, 1, 2}}};
  ExportOptions o;
  const std::string pbrt = pbrt_v4_scene(two_band(), o, &mesh);
  EXPECT_NE(pbrt.find("\"point3 P\" [ -5 -5 0 5 -5 0 -5 5 -2 ]"), std::string::npos) << pbrt;
  EXPECT_NE(pbrt.find("\"integer indices\" [ 0 1 2 ]"), std::string::npos);
  const std::string xml = mitsuba3_xml(two_band(), o, &mesh, "scene.xml.ply");
  EXPECT_NE(xml.find("<string name=\"filename\" value=\"scene.xml.ply\"/>"), std::string::npos);
  const std::string ply = ply_binary(mesh, o);
  const std::size_t body = ply.find("end_header\n") + 11;
  ASSERT_EQ(ply.size(), body + 3 * 3 * sizeof(float) + 1 + 3 * sizeof(std::int32_t));
  float x0 = 0;
  std::memcpy(&x0, ply.data() + body, sizeof x0);
  EXPECT_EQ(x0, -5.0f);
}

TEST(SceneExport, SemiInfiniteIsAThousandMeanFreePaths) {
  SceneMaterial m = two_band();
  m.thickness_mm = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(m.slab_thickness_mm(), kSemiInfiniteOpticalThickness / 5.0);
}

TEST(SceneExport, ErrorsNameTheField) {
  ExportOptions o;
  o.scene_unit_mm = 0;
  try {
    (void)mitsuba3_xml(two_band(), o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene_unit_mm"), std::string::npos);
  }
  SceneMaterial m = two_band();
  m.bands[1].sigma_a_per_mm = -1;
  try {
    (void)pbrt_v4_scene(m, ExportOptions{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bands[1].sigma_a_per_mm"), std::string::npos);
  }
  SceneMesh bad{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 3}}};
  EXPECT_THROW((void)pbrt_v4_scene(two_band(), ExportOptions{}, &bad), Error);
  EXPECT_THROW((void)parse_colour("cmyk"), Error);
  EXPECT_THROW((void)parse_lighting("sun"), Error);
}

}  // namespace
}  // namespace appfab::scene
