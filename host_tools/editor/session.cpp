#include "appfab/editor_server/session.h"

#include <cmath>
#include <filesystem>
#include <regex>
#include <system_error>

#include "appfab/core/error.h"
#include "appfab/editor/colour_variations.h"
#include "appfab/fit/single.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/measurement.h"
#include "appfab/io/png.h"
#include "appfab/recipe/dilution.h"

namespace appfab::editor_server {

namespace fs = std::filesystem;

void SessionInputs::validate() const {
  require(!pigments_path.empty(), "pigments_path: must name an appfab.pigments file");
  require(thickness_mm == 0 || thickness_mm > 0, "thickness_mm", thickness_mm,
          "must be > 0 or +inf (0: the recipe's own)");
  require(!export_dir.empty(), "export_dir: must name a folder");
  options.validate();
}

namespace {

// The eta of the forward model: the target's, else the recipe's prediction, else §3.3's 1.41.
double eta_of(const std::optional<Measurement>& target, const std::optional<recipe::Recipe>& start) {
  if (target) return target->eta;
  if (start) {
    const auto it = start->prediction.find("eta");
    if (it != start->prediction.end() && it->is_number()) return it->get<double>();
  }
  return 1.41;
}

std::string relative_image(const std::string& name, std::uint64_t revision) {
  return "api/image/" + name + ".png?rev=" + std::to_string(revision);
}

const editor::Variation* find_variation(const editor::EditorState& st, const std::string& id) {
  for (const auto& v : st.variations)
    if (v.name == id) return &v;
  return nullptr;
}

std::string variation_names(const editor::EditorState& st) {
  std::string names;
  for (const auto& v : st.variations) names += (names.empty() ? "" : ", ") + v.name;
  return names;
}

bool same_file(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return false;
  std::error_code ec;
  return fs::equivalent(a, b, ec) && !ec;
}

}  // namespace

Session::Session(SessionInputs inputs) : inputs_(std::move(inputs)) {
  inputs_.validate();
  pigments_ = fit::read_pigments(inputs_.pigments_path);
  std::optional<recipe::Recipe> start;
  if (!inputs_.recipe_path.empty()) start = recipe::read_recipe(inputs_.recipe_path);
  std::optional<Measurement> target;
  if (!inputs_.target_path.empty()) target = read_measurement(inputs_.target_path);
  const double eta = eta_of(target, start);
  require(std::isfinite(eta) && eta > 1 && eta <= 3, "eta", eta, "must be in (1, 3]");
  model_ = fit::ForwardModel::at_eta(eta);
  editor_.emplace(pigments_, model_, inputs_.illuminant);

  recipe::Recipe r;
  if (start) {
    r = *start;
  } else {
    r.name = "start";
    for (const auto& p : editor::pigment_names(pigments_)) r.concentrations[p] = kDefaultStartFraction;
  }
  if (inputs_.thickness_mm != 0)
    r.thickness_mm = inputs_.thickness_mm;
  else if (std::isinf(r.thickness_mm) && target)
    r.thickness_mm = target->thickness_mm;

  if (target) {
    // Its eta must be the model's and its bands the pigments' (errors name the file).
    const editor::Target checked = editor_->target_from_measurement(*target, "'" + inputs_.target_path + "'");
    const std::vector<double>& rho = checked.rho;
    std::optional<editor::Slab> slab;
    try {
      fit::SingleFitOptions fit_options;
      const fit::MaterialFit fitted = fit::fit_material(model_, *target, fit_options);
      slab = editor::slab_from_fit(fitted, model_, rho);
    } catch (const Error& e) {
      target_preview_reason_ = std::string("the target's bands could not be fitted: ") + e.what();
    }
    target_ =
        editor_->target_from_rho(target->sample.empty() ? inputs_.target_path : target->sample, rho, slab);
  }
  evaluate(r);
  history_.push(editor::Editor::history_entry(state_.current, "start"));
}

void Session::evaluate(const recipe::Recipe& r) {
  state_ = editor_->evaluate(r, target_, inputs_.options);
  ++revision_;
  png_cache_.clear();
}

nlohmann::json Session::state() {
  nlohmann::json j = editor::to_json(state_, false);
  j["revision"] = revision_;
  j["can_undo"] = history_.can_undo();
  j["can_redo"] = history_.can_redo();
  nlohmann::json hist = nlohmann::json::array();
  for (const auto& e : history_.entries()) {
    hist.push_back({{"label", e.label},
                    {"lab", {{"L", e.lab.L}, {"a", e.lab.a}, {"b", e.lab.b}}},
                    {"delta_e00_to_target",
                     e.delta_e00_to_target ? nlohmann::json(*e.delta_e00_to_target) : nlohmann::json()}});
  }
  j["history"] = hist;
  j["history_index"] = history_.index();
  j["illuminant"] = inputs_.illuminant;
  const double d = state_.current.recipe.thickness_mm;
  j["thickness_mm"] = std::isinf(d) ? nlohmann::json() : nlohmann::json(d);
  const auto path_or_null = [](const std::string& p) {
    return p.empty() ? nlohmann::json() : nlohmann::json(p);
  };
  j["inputs"] = {{"pigments", inputs_.pigments_path},
                 {"recipe", path_or_null(inputs_.recipe_path)},
                 {"target", path_or_null(inputs_.target_path)},
                 {"export_dir", inputs_.export_dir}};
  // Each picture twice: its URL, and the PNG itself as a data URL (a shadow edge is ~2 kB), so the
  // page shows a new state without thirteen more requests.
  const auto add_image = [&](nlohmann::json& at, const std::string& name) {
    const std::optional<std::string> png = image_png(name);
    at["image"] = png ? nlohmann::json(relative_image(name, revision_)) : nlohmann::json();
    at["image_data"] =
        png ? nlohmann::json("data:image/png;base64," +
                             editor::base64(reinterpret_cast<const std::uint8_t*>(png->data()), png->size()))
            : nlohmann::json();
  };
  add_image(j["current"], "current");
  for (auto& v : j["variations"]) add_image(v, v["name"].get<std::string>());
  if (j["target"].is_object()) {
    add_image(j["target"], "target");
    if (!target_preview_reason_.empty()) j["target"]["preview_reason"] = target_preview_reason_;
  }
  return j;
}

void Session::choose(const std::string& id) {
  const editor::Variation* v = find_variation(state_, id);
  if (!v)
    throw Error(ErrorCode::kNotFound,
                "variation '" + id + "': no such variation (" + variation_names(state_) + ")");
  if (!v->available || !v->state)
    throw Error(ErrorCode::kUnsupported, "variation '" + id + "' is unavailable: " + v->reason);
  const recipe::Recipe next = v->state->recipe;
  evaluate(next);
  history_.push(editor::Editor::history_entry(state_.current, id));
}

void Session::set_steps(std::optional<double> colour_step, std::optional<double> translucency_step) {
  editor::EditorOptions options = inputs_.options;
  if (colour_step) options.lab_step = *colour_step;
  if (translucency_step) options.sigma_t_scale = *translucency_step;
  options.validate();  // names lab_step / sigma_t_scale
  inputs_.options = options;
  evaluate(state_.current.recipe);
}

void Session::undo() {
  if (!history_.can_undo()) throw Error(ErrorCode::kUnsupported, "undo: nothing to undo");
  evaluate(history_.undo().recipe);
}

void Session::redo() {
  if (!history_.can_redo()) throw Error(ErrorCode::kUnsupported, "redo: nothing to redo");
  evaluate(history_.redo().recipe);
}

void Session::set_recipe(const std::map<std::string, double>& concentrations) {
  recipe::Recipe r = state_.current.recipe;
  r.name = "edited";
  r.concentrations.clear();
  for (const auto& [name, fraction] : concentrations) {
    if (name == pigments_.base)
      throw Error(ErrorCode::kInvalidArgument,
                  "concentrations." + name + ": the base is the remainder, not a pigment");
    pigments_.index(name);  // Error(kNotFound) naming an unknown pigment
    require(std::isfinite(fraction) && fraction >= 0, "concentrations." + name, fraction, "must be >= 0");
    if (fraction > 0) r.concentrations[name] = fraction;
  }
  r.validate();  // each fraction <= max_fraction, the sum <= 1
  evaluate(r);
  history_.push(editor::Editor::history_entry(state_.current, "edit"));
}

recipe::Recipe Session::export_recipe(const std::string& name) const {
  recipe::Recipe r = state_.current.recipe;
  r.name = name;
  nlohmann::json labels = nlohmann::json::array();
  for (std::size_t i = 0; i <= history_.index() && i < history_.entries().size(); ++i)
    labels.push_back(history_.entries()[i].label);
  r.provenance["written_by"] = "appfab editor";
  r.provenance["pigments"] = inputs_.pigments_path;
  if (!inputs_.target_path.empty()) r.provenance["target"] = inputs_.target_path;
  r.provenance["illuminant"] = inputs_.illuminant;
  r.provenance["edits"] = labels;
  r.validate();
  return r;
}

nlohmann::json Session::plan_json(const recipe::Recipe& r, std::string* text) const {
  const recipe::DilutionPlan plan = recipe::plan_dilutions({r}, inputs_.options.gamut.dilution);
  nlohmann::json doc;
  to_json(doc, plan);
  if (text) *text = plan.to_text();
  return doc;
}

nlohmann::json Session::export_files(const std::string& name) {
  static const std::regex kStem("[A-Za-z0-9_][A-Za-z0-9._-]{0,63}");
  if (!std::regex_match(name, kStem))
    throw Error(
        ErrorCode::kInvalidArgument,
        "name '" + name + "': must be a plain file stem (letters, digits, '.', '_', '-'; at most 64)");
  const recipe::Recipe r = export_recipe(name);
  nlohmann::json recipe_doc;
  to_json(recipe_doc, r);
  std::string plan_text;
  const nlohmann::json plan_doc = plan_json(r, &plan_text);

  const fs::path dir(inputs_.export_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw Error(ErrorCode::kIo,
                "--export-dir = '" + inputs_.export_dir + "': cannot create the folder: " + ec.message());
  const std::map<std::string, std::pair<std::string, std::string>> files = {
      {"recipe", {(dir / (name + ".recipe.json")).string(), recipe_doc.dump(2) + "\n"}},
      {"plan", {(dir / (name + ".plan.json")).string(), plan_doc.dump(2) + "\n"}},
      {"plan_text", {(dir / (name + ".plan.txt")).string(), plan_text}}};
  for (const auto& [what, file] : files)
    for (const std::string& input : {inputs_.pigments_path, inputs_.recipe_path, inputs_.target_path})
      if (same_file(file.first, input))
        throw Error(ErrorCode::kInvalidArgument, "export '" + name + "': " + file.first + " is the input '" +
                                                     input + "'; choose another name");
  std::vector<std::string> written;
  try {
    for (const auto& [what, file] : files) {
      write_file_atomic(file.first, file.second);
      written.push_back(file.first);
    }
  } catch (...) {
    for (const auto& p : written) fs::remove(p, ec);  // all or none
    throw;
  }
  nlohmann::json out = {{"files", nlohmann::json::object()}};
  for (const auto& [what, file] : files) out["files"][what] = fs::absolute(file.first, ec).string();
  return out;
}

std::optional<std::string> Session::image_png(const std::string& name) {
  if (const auto it = png_cache_.find(name); it != png_cache_.end()) return it->second;
  const Image8* rgb = nullptr;
  if (name == "current") {
    rgb = &state_.current.preview.rgb;
  } else if (name == "target") {
    if (state_.target_preview) rgb = &state_.target_preview->rgb;
  } else if (const auto* v = find_variation(state_, name); v && v->state) {
    rgb = &v->state->preview.rgb;
  }
  if (!rgb || rgb->empty()) return std::nullopt;
  // Every row of a shadow edge is the same: zlib's fastest level already packs it to a few kB.
  return png_cache_[name] = encode_png(*rgb, 1);
}

std::optional<Download> Session::download(const std::string& name) {
  if (name == "recipe.json") {
    nlohmann::json doc;
    to_json(doc, export_recipe("recipe"));
    return Download{"application/json", doc.dump(2) + "\n"};
  }
  if (name == "plan.json")
    return Download{"application/json", plan_json(export_recipe("recipe"), nullptr).dump(2) + "\n"};
  if (name == "plan.txt") {
    std::string text;
    plan_json(export_recipe("recipe"), &text);
    return Download{"text/plain; charset=utf-8", text};
  }
  return std::nullopt;
}

}  // namespace appfab::editor_server
