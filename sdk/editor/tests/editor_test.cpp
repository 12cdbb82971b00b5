// The editor's state: the twelve variations, their gamut and their JSON.
#include "appfab/editor/editor.h"

#include <gtest/gtest.h>

#include "appfab/color/difference.h"
#include "appfab/core/error.h"
#include "test_recipes.h"

namespace appfab::editor {
namespace {

TEST(Editor, TwelveVariationsAroundASixPigmentRecipe) {
  const Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  EditorOptions o;
  o.preview.width_px = 64;
  o.preview.height_px = 16;
  const recipe::Recipe r = testing::six_pigment_recipe();
  const Target target = ed.target_from_rho("t", ed.state_of(r, std::nullopt, o).rho);
  const EditorState st = ed.evaluate(r, target, o);
  ASSERT_EQ(st.variations.size(), 12u);
  const char* names[] = {"+L", "-L", "+a", "-a", "+b", "-b", "+T", "-T", "+S", "-S", "+R", "-R"};
  for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(st.variations[i].name, names[i]);
  EXPECT_TRUE(st.current.available) << st.current.reason;
  EXPECT_NEAR(*st.current.delta_e00_to_target, 0.0, 1e-9);
  EXPECT_EQ(st.current.preview.width_px, 64);
  for (const Variation& v : st.variations) {
    EXPECT_EQ(v.available, v.state.has_value()) << v.name;
    EXPECT_EQ(v.available, v.reason.empty()) << v.name << ": " << v.reason;
    if (!v.state) continue;
    for (const auto& [p, c] : v.state->recipe.concentrations) EXPECT_GE(c, 0.0) << v.name << " " << p;
    EXPECT_EQ(v.state->preview.rgb.data.size(), 64u * 16u * 3u);
    ASSERT_TRUE(v.state->delta_e00_to_target);
  }
  // +L by 2 ΔE*ab (within 10 %), and lighter.
  const Variation& up = st.variations[0];
  ASSERT_TRUE(up.available) << up.reason;
  EXPECT_NEAR(up.state->lab.L - st.current.lab.L, 2.0, 0.2);
  EXPECT_NEAR(color::delta_e_ab(up.state->lab, st.current.lab), 2.0, 0.2);
  // +T raises ⟨σ_t⟩ by 1.2, −T divides it by 1.2.
  ASSERT_TRUE(st.variations[6].available) << st.variations[6].reason;
  EXPECT_NEAR(st.variations[6].state->mean_sigma_t_per_mm / st.current.mean_sigma_t_per_mm, 1.2, 1e-9);
  if (st.variations[7].available) {
    EXPECT_NEAR(st.variations[7].state->mean_sigma_t_per_mm / st.current.mean_sigma_t_per_mm, 1 / 1.2, 1e-9);
  }
  const nlohmann::json j = to_json(st, true);
  EXPECT_EQ(j["format"], "appfab.editor_state");
  EXPECT_EQ(j["variations"].size(), 12u);
  EXPECT_EQ(j["current"]["preview"]["rgb8_base64"].get<std::string>().size(), 64u * 16u * 3u / 3u * 4u);
  EXPECT_EQ(j["jacobian"]["rank"], 3);
}

TEST(Editor, AVariationOutOfGamutIsUnavailableWithItsReason) {
  const Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  EditorOptions o;
  o.previews = false;
  // Two pigments only, near the master batch limit: most moves leave the gamut.
  recipe::Recipe r;
  r.concentrations = {{"white", 0.0499}, {"red", 0.001}};
  r.thickness_mm = 10.0;
  const EditorState st = ed.evaluate(r, std::nullopt, o);
  int unavailable = 0;
  for (const Variation& v : st.variations)
    if (!v.available) {
      ++unavailable;
      EXPECT_FALSE(v.reason.empty()) << v.name;
    }
  EXPECT_GT(unavailable, 0);
  bool below_zero = false;
  for (const Variation& v : st.variations) below_zero |= v.reason.find("below 0") != std::string::npos;
  EXPECT_TRUE(below_zero);
}

TEST(Editor, Base64IsRfc4648) {
  const std::uint8_t f[] = {'f', 'o', 'o', 'b', 'a', 'r'};
  EXPECT_EQ(base64(f, 0), "");  // RFC 4648 §10 test vectors
  EXPECT_EQ(base64(f, 1), "Zg==");
  EXPECT_EQ(base64(f, 2), "Zm8=");
  EXPECT_EQ(base64(f, 3), "Zm9v");
  EXPECT_EQ(base64(f, 6), "Zm9vYmFy");
}

TEST(Editor, BadInputsNameTheField) {
  const Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  EditorOptions o;
  recipe::Recipe r = testing::six_pigment_recipe();
  r.concentrations["gold"] = 0.001;
  EXPECT_THROW(ed.evaluate(r, std::nullopt, o), Error);
  o.lab_step = -1;
  try {
    ed.evaluate(testing::six_pigment_recipe(), std::nullopt, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lab_step"), std::string::npos);
  }
}

}  // namespace
}  // namespace appfab::editor
