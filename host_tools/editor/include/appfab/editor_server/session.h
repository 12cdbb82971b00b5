// The editing session behind `appfab editor` (spec §3.7, Fig. 3.7; docs/editor.md "API"): the
// current recipe, its twelve variations with their shadow-edge previews (sdk/editor), the undo/redo
// history, and the export of the recipe with its weighing plan (recipe/dilution.h, §3.8).
//
// Contract
//   SessionInputs: pigments_path (appfab.pigments, required); recipe_path (appfab.recipe; empty:
//   every pigment at kDefaultStartFraction); target_path (appfab.measurement; empty: no target);
//   thickness_mm > 0 or +inf, or 0 for the recipe's own (a target's thickness when the recipe has
//   none); eta of the forward model: the target's, else the recipe's prediction.eta, else 1.41;
//   illuminant by color::illuminant name; export_dir: the folder POST /api/export writes into
//   (created when missing); editor options (steps, preview size, gamut with the dilution options
//   the exported plan uses). validate() throws Error(kInvalidArgument) naming the field.
//   Session(inputs): reads the files (their readers' errors name them), fits the target's bands
//   (fit::fit_material) for its shadow-edge preview — when that fit fails the target keeps its
//   colour and ρ and has no preview, and the reason is in state()["target"]["preview_reason"] —
//   and evaluates the start. Every change (choose, set_steps, undo, redo, set_recipe) evaluates the
//   new state at once and increments revision(); the images of a revision are encoded once, when
//   first asked for.
//   Requests it refuses (Backend's codes): an unknown variation or pigment Error(kNotFound); an
//   unavailable variation, nothing to undo or redo Error(kUnsupported); a step or a concentration
//   out of range (negative, above the recipe's max_fraction, not finite, summing over 1)
//   Error(kInvalidArgument or kFormat) naming it; an export name that is not a plain file stem
//   ([A-Za-z0-9_][A-Za-z0-9._-]{0,63}), or files that would replace an input, Error(kInvalidArgument);
//   a recipe the planner cannot weigh out: its Error. export_files writes <name>.recipe.json,
//   <name>.plan.json and <name>.plan.txt atomically, all or none.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "appfab/editor/editor.h"
#include "appfab/editor/history.h"
#include "appfab/editor_server/server.h"
#include "appfab/fit/forward.h"
#include "appfab/fit/pigments.h"

namespace appfab::editor_server {

// The start without --recipe: 0.1 % of every pigment, a light tint well inside the master batch.
inline constexpr double kDefaultStartFraction = 1e-3;

struct SessionInputs {
  std::string pigments_path;
  std::string recipe_path;
  std::string target_path;
  double thickness_mm = 0.0;  // 0: the recipe's
  std::string illuminant = "D65";
  std::string export_dir = ".";
  editor::EditorOptions options;
  void validate() const;
};

class Session final : public Backend {
 public:
  explicit Session(SessionInputs inputs);

  nlohmann::json state() override;
  void choose(const std::string& id) override;
  void set_steps(std::optional<double> colour_step, std::optional<double> translucency_step) override;
  void undo() override;
  void redo() override;
  void set_recipe(const std::map<std::string, double>& concentrations) override;
  nlohmann::json export_files(const std::string& name) override;
  std::optional<std::string> image_png(const std::string& name) override;
  std::optional<Download> download(const std::string& name) override;

  std::uint64_t revision() const { return revision_; }
  const editor::EditorState& editor_state() const { return state_; }
  const editor::History& history() const { return history_; }

 private:
  void evaluate(const recipe::Recipe& r);
  recipe::Recipe export_recipe(const std::string& name) const;
  nlohmann::json plan_json(const recipe::Recipe& r, std::string* text) const;

  SessionInputs inputs_;
  fit::PigmentSet pigments_;
  fit::ForwardModel model_;
  std::optional<editor::Editor> editor_;
  std::optional<editor::Target> target_;
  std::string target_preview_reason_;
  editor::History history_;
  editor::EditorState state_;
  std::uint64_t revision_ = 0;
  std::map<std::string, std::string> png_cache_;  // of this revision
};

}  // namespace appfab::editor_server
