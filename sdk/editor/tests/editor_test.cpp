// The editor's state: the twelve variations, their gamut and their JSON.
#include "appfab/editor/editor.h"

#include <gtest/gtest.h>

#include "appfab/color/difference.h"
#include "appfab/core/error.h"
#include "test_recipes.h"

namespace appfab::editor {
namespace {

EditorOptions small_previews(int width_px, int height_px) {
  EditorOptions o;
  o.preview.width_px = width_px;
  o.preview.height_px = height_px;
  return o;
}

TEST(Editor, TwelveVariationsAroundASixPigmentRecipe) {
  const Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  const EditorOptions o = small_previews(64, 16);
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
  r = testing::six_pigment_recipe();
  r.concentrations["red"] = -0.001;
  try {
    ed.evaluate(r, std::nullopt, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pigment 'red'"), std::string::npos) << e.what();
  }
  r = testing::six_pigment_recipe();
  r.concentrations["white"] = 0.2;  // over the master batch: shown, not available
  const RecipeState over = ed.state_of(r, std::nullopt, o);
  EXPECT_FALSE(over.available);
  EXPECT_NE(over.reason.find("above the master batch"), std::string::npos) << over.reason;
  o.lab_step = -1;
  try {
    ed.evaluate(testing::six_pigment_recipe(), std::nullopt, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lab_step"), std::string::npos);
  }
}

TEST(Editor, ResultDoesNotDependOnTheThreadCount) {
  const Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  EditorOptions o = small_previews(32, 4);
  o.threads = 1;
  const nlohmann::json one = to_json(ed.evaluate(testing::six_pigment_recipe(), std::nullopt, o), true);
  o.threads = 3;
  const nlohmann::json three = to_json(ed.evaluate(testing::six_pigment_recipe(), std::nullopt, o), true);
  EXPECT_EQ(one, three);
}

TEST(Editor, TargetFromAMeasurementChecksBandsAndEta) {
  const Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  Measurement m;
  m.eta = 1.41;
  for (double nm : {465.0, 530.0, 630.0}) {
    BandMeasurement b;
    b.centre_nm = nm;
    b.rho = 0.5;
    m.bands.push_back(b);
  }
  const Target t = ed.target_from_measurement(m, "'m.json'");
  EXPECT_EQ(t.rho, (std::vector<double>{0.5, 0.5, 0.5}));
  m.bands[1].centre_nm = 550;
  EXPECT_THROW(ed.target_from_measurement(m, "'m.json'"), Error);
  m.bands[1].centre_nm = 530;
  m.eta = 1.5;
  EXPECT_THROW(ed.target_from_measurement(m, "'m.json'"), Error);
}

TEST(Editor, OptionsFromARequestNameTheField) {
  const EditorOptions o = options_from_json(
      nlohmann::json::parse(R"({"lab_step": 1.5, "preview": {"width_px": 64, "mm_per_px": 0.1}})"),
      "request");
  EXPECT_EQ(o.lab_step, 1.5);
  EXPECT_EQ(o.sigma_t_scale, EditorOptions{}.sigma_t_scale);
  EXPECT_EQ(o.preview.width_px, 64);
  EXPECT_EQ(o.preview.height_px, 256);
  EXPECT_EQ(o.preview.mm_per_px, 0.1);
  const auto message = [](const char* text) {
    try {
      options_from_json(nlohmann::json::parse(text), "request");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(R"({"lab_step": "big"})").find("lab_step"), std::string::npos);
  EXPECT_NE(message(R"({"sigma_t_scale": 0.5})").find("sigma_t_scale"), std::string::npos);
  EXPECT_NE(message(R"({"preview": {"width_px": 1e9}})").find("width_px"), std::string::npos);
  EXPECT_NE(message(R"([1, 2])").find("object"), std::string::npos);
}

TEST(Editor, SlabFromAFitUsesTheTableOrTheMeasuredRho) {
  fit::MaterialFit mf;
  mf.thickness_mm = 10.0;
  for (double nm : {465.0, 530.0, 630.0}) {
    fit::BandFit b;
    b.centre_nm = nm;
    b.albedo = 0.99;
    b.sigma_t_per_mm = 2.0;
    mf.bands.push_back(b);
  }
  const fit::ForwardModel model;
  const Slab from_table = slab_from_fit(mf, model);
  ASSERT_EQ(from_table.bands.size(), 3u);
  EXPECT_EQ(from_table.bands[1].rho, model.rho(0.99, 2.0, 10.0));
  EXPECT_EQ(from_table.bands[2].sigma_t_per_mm, 2.0);
  const Slab measured = slab_from_fit(mf, model, std::vector<double>{0.4, 0.5, 0.6});
  EXPECT_EQ(measured.rho(), (std::vector<double>{0.4, 0.5, 0.6}));
  EXPECT_THROW(slab_from_fit(mf, model, std::vector<double>{0.4}), Error);
}

}  // namespace
}  // namespace appfab::editor
