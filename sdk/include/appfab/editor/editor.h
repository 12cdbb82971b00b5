// The appearance editor's state (spec §3.7, Fig. 3.7): the current recipe and its twelve variations —
// ±L*, ±a*, ±b* (colour, §3.7.2) and ±T, ±S, ±R (translucency, §3.7.3) — each with its recipe, colour,
// ρ per band, ⟨σ_t⟩, availability (gamut.h) and a shadow-edge preview (shadow_edge.h). This is what
// the editor's web page (`appfab editor`) serves; to_json() is its wire format (docs/editor.md).
//
// Contract
//   Editor(pigments, model, illuminant): the pigment set (validated), the forward model (its ρ table
//   must outlive the editor) and the illuminant the colours are computed under (color::illuminant
//   names: "D65", "A", "planck:4700"); colours use recipe::RecipeColorModel::with_defaults.
//   evaluate(recipe, target, options):
//     current: the recipe's state (fractions_of(): unknown pigments are Error(kNotFound)); a recipe
//       outside the gamut is still shown, with `available` false and the reason.
//     colour variations "+L" "-L" "+a" "-a" "+b" "-b": Δx = V_Lab ΔLab with ΔLab = ±lab_step along
//       that axis (CIELAB units, i.e. ΔE*ab = lab_step to first order; colour_variations.h).
//     translucency variations "+T" "-T": x + α T with α chosen so that ⟨σ_t⟩ becomes s ⟨σ_t⟩ (+T) or
//       ⟨σ_t⟩ / s (−T), s = sigma_t_scale (exact: ⟨σ_t⟩ is affine in x); "+S" "-S" "+R" "-R": x ± ℓ S,
//       x ± ℓ R with ℓ = (s − 1) |x| (the length of scaling x by s).
//     A variation is unavailable (state absent, `reason` set) when its direction does not exist
//     (too few pigments, rank-deficient Jacobian: translucency.h, colour_variations.h), when it leaves
//     the gamut (gamut.h, never clamped), or when the model cannot evaluate it (the ρ table's range:
//     the Error's message is the reason).
//     Every state holds: recipe (with prediction {rho, lab, mean_sigma_t_per_mm}), fractions x, ρ per
//     band, Lab, sRGB swatch (clipping reported), ⟨σ_t⟩, the slab (α, σ_t, ρ per band), the profile
//     R_d(r) per band at profile_r_mm (profile_samples radii from 0 to profile_r_max_mm, 1/mm²), the
//     CIEDE2000 distance to the target's Lab when a target is given, and the preview (width × height
//     px at mm_per_px, EdgeImage; options.previews = false leaves it empty).
//   Target: ρ per band (a measurement's ρ̄ or a recipe's ρ) in the pigment set's band order, its Lab
//   taken through the same colorimeter; the slab (optional) gives its own shadow-edge preview.
//   EditorOptions::validate(): lab_step finite and > 0, sigma_t_scale finite and > 1, profile_samples
//   in [2, 4096], profile_r_max_mm finite and > 0, the preview and gamut options.
//   to_json(state, previews): the state as JSON ("appfab.editor_state" v1, docs/editor.md and
//   docs/formats.md); previews = true adds each preview's RGB8 pixels as base64 ("rgb8_base64", row
//   major, 3 bytes a pixel).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "appfab/color/colorimetry.h"
#include "appfab/color/srgb.h"
#include "appfab/editor/colour_variations.h"
#include "appfab/editor/gamut.h"
#include "appfab/editor/history.h"
#include "appfab/editor/shadow_edge.h"
#include "appfab/editor/translucency.h"
#include "appfab/fit/forward.h"
#include "appfab/fit/pigments.h"
#include "appfab/recipe/color.h"
#include "appfab/recipe/recipe.h"

namespace appfab::editor {

inline constexpr int kEditorStateFormatVersion = 1;

struct EditorOptions {
  double lab_step = 2.0;       // ΔE*ab of a colour variation
  double sigma_t_scale = 1.2;  // s of a T variation
  EdgeOptions preview;         // 256² px at 0.05 mm/px
  bool previews = true;        // render the shadow-edge images
  GamutLimits gamut;
  int profile_samples = 64;
  double profile_r_max_mm = 5.0;
  void validate() const;
};

struct Target {
  std::string name;
  std::vector<double> rho;   // per band, ρ table convention (inside to inside)
  std::optional<Slab> slab;  // for its preview (slab_from_fit / slab_from_mix)
};

struct RecipeState {
  recipe::Recipe recipe;
  std::vector<double> fractions;  // pigment_names() order
  std::vector<double> rho;
  color::Lab lab;
  color::SrgbColour swatch;
  double mean_sigma_t_per_mm = 0.0;
  Slab slab;
  std::vector<double> profile_r_mm;
  std::vector<std::vector<double>> profile;  // [band][radius], 1/mm²
  std::optional<double> delta_e00_to_target;
  bool available = true;  // inside the gamut
  std::string reason;     // why not
  EdgeImage preview;
};

struct Variation {
  std::string name;  // "+L" "-L" "+a" "-a" "+b" "-b" "+T" "-T" "+S" "-S" "+R" "-R"
  std::string kind;  // "colour" | "translucency"
  bool available = false;
  std::string reason;                   // set when unavailable
  std::vector<double> delta_fractions;  // Δx (empty when the direction does not exist)
  std::optional<RecipeState> state;     // when available
};

struct EditorState {
  std::vector<std::string> pigments;  // pigment_names()
  std::vector<double> band_centres_nm;
  RecipeState current;
  std::optional<Target> target;
  std::optional<color::Lab> target_lab;
  std::optional<color::SrgbColour> target_srgb;
  std::optional<EdgeImage> target_preview;
  std::vector<Variation> variations;  // the twelve, in the order of the names above
  ColourJacobian jacobian;
  TranslucencyBasis translucency;
  EditorOptions options;
};

class Editor {
 public:
  Editor(const fit::PigmentSet& pigments, const fit::ForwardModel& model,
         const std::string& illuminant = "D65");

  EditorState evaluate(const recipe::Recipe& recipe, const std::optional<Target>& target,
                       const EditorOptions& options) const;
  // One recipe's state (no variations).
  RecipeState state_of(const recipe::Recipe& recipe, const std::optional<Target>& target,
                       const EditorOptions& options) const;
  // A target from band values (ρ̄ of a measurement).
  Target target_from_rho(const std::string& name, const std::vector<double>& rho,
                         const std::optional<Slab>& slab = std::nullopt) const;

  static HistoryEntry history_entry(const RecipeState& state, const std::string& label);

  const fit::PigmentSet& pigments() const { return pigments_; }
  const fit::ForwardModel& model() const { return model_; }
  const recipe::RecipeColorModel& colour_model() const { return colour_; }
  const std::string& illuminant() const { return illuminant_; }

 private:
  fit::PigmentSet pigments_;
  fit::ForwardModel model_;
  std::string illuminant_;
  recipe::RecipeColorModel colour_;
};

nlohmann::json to_json(const RecipeState& state, bool previews);
nlohmann::json to_json(const EditorState& state, bool previews);
std::string base64(const std::uint8_t* data, std::size_t size);

}  // namespace appfab::editor
