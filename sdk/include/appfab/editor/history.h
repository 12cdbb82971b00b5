// Undo/redo history of the recipes an editing session went through (spec §3.7: "the current recipe
// gets updated and the process repeats").
//
// Contract
//   Each entry holds the recipe, its predicted ρ per band, Lab, ⟨σ_t⟩, its profile (R_d(r) per band
//   at profile_r_mm, 1/mm², eq. 3.1) and the CIEDE2000 distance to the session's target (absent
//   without one), with the label of the step that made it ("start", "+L", "-T", ...).
//   push() makes an entry current and drops every entry after the previous current one (the redo
//   branch), as editors do. undo()/redo() move the current entry one step and return it;
//   Error(kInvalidArgument) "history: nothing to undo" / "nothing to redo" at either end; current()
//   of an empty history is Error(kInvalidArgument) too. At most `capacity` entries are kept (default
//   1000; the oldest go first).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "appfab/color/colorimetry.h"
#include "appfab/recipe/recipe.h"

namespace appfab::editor {

struct HistoryEntry {
  std::string label;
  recipe::Recipe recipe;
  std::vector<double> rho;
  color::Lab lab;
  double mean_sigma_t_per_mm = 0.0;
  std::vector<double> profile_r_mm;
  std::vector<std::vector<double>> profile;  // [band][radius], 1/mm²
  std::optional<double> delta_e00_to_target;
};

class History {
 public:
  explicit History(std::size_t capacity = 1000);
  void push(HistoryEntry entry);
  const HistoryEntry& undo();
  const HistoryEntry& redo();
  const HistoryEntry& current() const;
  bool can_undo() const { return index_ > 0 && !entries_.empty(); }
  bool can_redo() const { return !entries_.empty() && index_ + 1 < entries_.size(); }
  bool empty() const { return entries_.empty(); }
  std::size_t size() const { return entries_.size(); }
  std::size_t index() const { return index_; }
  const std::vector<HistoryEntry>& entries() const { return entries_; }

 private:
  std::size_t capacity_;
  std::vector<HistoryEntry> entries_;
  std::size_t index_ = 0;
};

// The recipe's fields as recipe::to_json writes them ("appfab.recipe" v1), without its validation: a
// current recipe outside the gamut is still shown.
nlohmann::json recipe_json(const recipe::Recipe& r);
nlohmann::json to_json(const HistoryEntry& entry);
nlohmann::json to_json(const History& history);

}  // namespace appfab::editor
