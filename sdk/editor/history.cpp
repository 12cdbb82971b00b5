#include "appfab/editor/history.h"

#include <cmath>

#include "appfab/core/error.h"

namespace appfab::editor {

History::History(std::size_t capacity) : capacity_(capacity) {
  require(capacity >= 1, "history capacity", static_cast<double>(capacity), "must be >= 1");
}

void History::push(HistoryEntry entry) {
  if (!entries_.empty()) entries_.resize(index_ + 1);  // drop the redo branch
  entries_.push_back(std::move(entry));
  if (entries_.size() > capacity_) entries_.erase(entries_.begin());
  index_ = entries_.size() - 1;
}

const HistoryEntry& History::undo() {
  if (!can_undo()) throw Error(ErrorCode::kInvalidArgument, "history: nothing to undo");
  return entries_[--index_];
}

const HistoryEntry& History::redo() {
  if (!can_redo()) throw Error(ErrorCode::kInvalidArgument, "history: nothing to redo");
  return entries_[++index_];
}

const HistoryEntry& History::current() const {
  if (entries_.empty()) throw Error(ErrorCode::kInvalidArgument, "history: empty");
  return entries_[index_];
}

nlohmann::json recipe_json(const recipe::Recipe& r) {
  return {{"format", "appfab.recipe"},
          {"version", recipe::kRecipeFormatVersion},
          {"name", r.name},
          {"concentrations", r.concentrations},
          {"max_fraction", r.max_fraction},
          {"thickness_mm", std::isinf(r.thickness_mm) ? nlohmann::json() : nlohmann::json(r.thickness_mm)},
          {"prediction", r.prediction},
          {"provenance", r.provenance}};
}

nlohmann::json to_json(const HistoryEntry& e) {
  nlohmann::json j = {{"label", e.label},
                      {"recipe", recipe_json(e.recipe)},
                      {"rho", e.rho},
                      {"lab", {e.lab.L, e.lab.a, e.lab.b}},
                      {"mean_sigma_t_per_mm", e.mean_sigma_t_per_mm},
                      {"profile_r_mm", e.profile_r_mm},
                      {"profile", e.profile}};
  j["delta_e00_to_target"] =
      e.delta_e00_to_target ? nlohmann::json(*e.delta_e00_to_target) : nlohmann::json();
  return j;
}

nlohmann::json to_json(const History& h) {
  nlohmann::json entries = nlohmann::json::array();
  for (const auto& e : h.entries()) entries.push_back(to_json(e));
  return {{"index", h.index()}, {"can_undo", h.can_undo()}, {"can_redo", h.can_redo()}, {"entries", entries}};
}

}  // namespace appfab::editor
