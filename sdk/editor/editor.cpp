#include "appfab/editor/editor.h"

#include <cmath>
#include <cstdio>

#include "appfab/color/difference.h"
#include "appfab/core/error.h"

namespace appfab::editor {

void EditorOptions::validate() const {
  require(std::isfinite(lab_step) && lab_step > 0, "lab_step", lab_step, "must be finite and > 0");
  require(std::isfinite(sigma_t_scale) && sigma_t_scale > 1, "sigma_t_scale", sigma_t_scale,
          "must be finite and > 1");
  require(profile_samples >= 2 && profile_samples <= 4096, "profile_samples", profile_samples,
          "must be in [2, 4096]");
  require(std::isfinite(profile_r_max_mm) && profile_r_max_mm > 0, "profile_r_max_mm", profile_r_max_mm,
          "must be finite and > 0");
  preview.validate();
  gamut.validate();
}

Editor::Editor(const fit::PigmentSet& pigments, const fit::ForwardModel& model, const std::string& illuminant)
    : pigments_(pigments),
      model_(model),
      illuminant_(illuminant),
      colour_(recipe::RecipeColorModel::with_defaults(pigments, model, illuminant)) {}

Target Editor::target_from_rho(const std::string& name, const std::vector<double>& rho,
                               const std::optional<Slab>& slab) const {
  if (rho.size() != pigments_.num_bands())
    throw Error(ErrorCode::kInvalidArgument, "target '" + name + "': " + std::to_string(rho.size()) +
                                                 " band values, the pigments have " +
                                                 std::to_string(pigments_.num_bands()) + " bands");
  for (double v : rho)
    if (!std::isfinite(v))
      throw Error(ErrorCode::kInvalidArgument, "target '" + name + "': rho must be finite");
  if (slab && slab->bands.size() != rho.size())
    throw Error(ErrorCode::kInvalidArgument,
                "target '" + name + "': its slab has " + std::to_string(slab->bands.size()) + " bands");
  return Target{name, rho, slab};
}

namespace {

// The state of fractions x (no gamut check; callers set available/reason).
RecipeState state_at(const Editor& ed, const recipe::Recipe& base, const std::vector<double>& x,
                     const std::optional<color::Lab>& target_lab, const EditorOptions& options) {
  const fit::PigmentSet& set = ed.pigments();
  RecipeState s;
  s.fractions = x;
  s.recipe = with_fractions(set, base, x);
  const std::vector<double> c = full_concentrations(set, x);
  s.slab = slab_from_mix(set, ed.model(), c, base.thickness_mm);  // eq. 3.13, 3.2
  s.rho = s.slab.rho();
  s.lab = ed.colour_model().lab_from_rho(s.rho);  // §3.7.1
  s.swatch = ed.colour_model().colorimeter().srgb(s.rho);
  s.mean_sigma_t_per_mm = mean_sigma_t_per_mm(set, c);
  if (target_lab) s.delta_e00_to_target = color::ciede2000(s.lab, *target_lab);
  const int n = options.profile_samples;
  s.profile_r_mm.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    s.profile_r_mm[static_cast<std::size_t>(i)] = options.profile_r_max_mm * i / (n - 1);
  for (const SlabBand& b : s.slab.bands) {
    std::vector<double> p(s.profile_r_mm.size());
    ed.model().profile(b.albedo, b.sigma_t_per_mm, base.thickness_mm, s.profile_r_mm, p.data());  // eq. 3.1
    s.profile.push_back(std::move(p));
  }
  s.recipe.prediction = {
      {"rho", s.rho}, {"lab", {s.lab.L, s.lab.a, s.lab.b}}, {"mean_sigma_t_per_mm", s.mean_sigma_t_per_mm}};
  if (options.previews)
    s.preview = render_shadow_edge(s.slab, ed.colour_model().colorimeter(), options.preview);
  return s;
}

Variation make_variation(const Editor& ed, const recipe::Recipe& base, const std::vector<double>& x,
                         const std::string& name, const std::string& kind,
                         const std::optional<Eigen::VectorXd>& delta, const std::string& missing_reason,
                         const std::optional<color::Lab>& target_lab, const EditorOptions& options) {
  Variation v;
  v.name = name;
  v.kind = kind;
  if (!delta) {
    v.reason = missing_reason;
    return v;
  }
  v.delta_fractions.assign(delta->data(), delta->data() + delta->size());
  std::vector<double> nx = x;
  for (std::size_t i = 0; i < nx.size(); ++i) nx[i] += (*delta)[static_cast<Eigen::Index>(i)];
  recipe::Recipe r = with_fractions(ed.pigments(), base, nx);
  r.provenance["editor"] = {{"variation", name}, {"from", base.concentrations}};
  if (auto why = infeasibility(ed.pigments(), r, options.gamut)) {  // never clamped
    v.reason = *why;
    return v;
  }
  try {
    v.state = state_at(ed, r, nx, target_lab, options);
    v.state->recipe.provenance = r.provenance;
  } catch (const Error& e) {  // e.g. outside the ρ table's range
    v.reason = std::string("the model cannot evaluate it: ") + e.what();
    return v;
  }
  v.available = true;
  return v;
}

}  // namespace

RecipeState Editor::state_of(const recipe::Recipe& recipe, const std::optional<Target>& target,
                             const EditorOptions& options) const {
  options.validate();
  require(!std::isnan(recipe.thickness_mm) && recipe.thickness_mm > 0, "thickness_mm", recipe.thickness_mm,
          "must be > 0 (or +inf)");
  std::optional<color::Lab> target_lab;
  if (target) target_lab = colour_.lab_from_rho(target->rho);
  const std::vector<double> x = fractions_of(pigments_, recipe);
  RecipeState s = state_at(*this, recipe, x, target_lab, options);
  s.recipe.name = recipe.name;
  s.recipe.provenance = recipe.provenance;
  if (auto why = infeasibility(pigments_, s.recipe, options.gamut)) {
    s.available = false;
    s.reason = *why;
  }
  return s;
}

EditorState Editor::evaluate(const recipe::Recipe& recipe, const std::optional<Target>& target,
                             const EditorOptions& options) const {
  EditorState st;
  st.options = options;
  st.pigments = pigment_names(pigments_);
  st.band_centres_nm = pigments_.band_centres_nm;
  st.current = state_of(recipe, target, options);
  if (target) {
    st.target = target;
    st.target_lab = colour_.lab_from_rho(target->rho);
    st.target_srgb = colour_.colorimeter().srgb(target->rho);
    if (target->slab && options.previews)
      st.target_preview = render_shadow_edge(*target->slab, colour_.colorimeter(), options.preview);
  }
  const std::vector<double>& x = st.current.fractions;
  const recipe::Recipe& base = st.current.recipe;
  st.jacobian = colour_jacobian(colour_, x, recipe.thickness_mm);   // §3.7.2
  st.translucency = translucency_basis(st.jacobian, pigments_, x);  // §3.7.3
  // Colour: ±lab_step along L*, a*, b*.
  const char* axes = "Lab";
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {+1, -1}) {
      const std::string name = std::string(sign > 0 ? "+" : "-") + axes[axis];
      std::optional<Eigen::VectorXd> delta;
      std::string why;
      if (st.jacobian.reachable(axis)) {
        color::Lab d{0, 0, 0};
        (axis == 0 ? d.L : axis == 1 ? d.a : d.b) = sign * options.lab_step;
        delta = colour_step(st.jacobian, d);  // Δc = V_Lab ΔLab
      } else {
        why = std::string("the pigments cannot move ") +
              (axis == 0   ? "L*"
               : axis == 1 ? "a*"
                           : "b*") +
              " independently (colour Jacobian of rank " + std::to_string(st.jacobian.rank) + ")";
      }
      st.variations.push_back(
          make_variation(*this, base, x, name, "colour", delta, why, st.target_lab, options));
    }
  // Translucency: ±T scales ⟨σ_t⟩ by s or 1/s; ±S, ±R of length (s − 1)|x|.
  const TranslucencyBasis& tb = st.translucency;
  const double s = options.sigma_t_scale;
  const double mean_t = st.current.mean_sigma_t_per_mm;
  for (int sign : {+1, -1}) {
    std::optional<Eigen::VectorXd> delta;
    if (tb.t) {
      const double slope = tb.gradient.dot(*tb.t);  // d⟨σ_t⟩ per unit length along T (exact)
      const double target_t = sign > 0 ? s * mean_t : mean_t / s;
      delta = *tb.t * ((target_t - mean_t) / slope);
    }
    st.variations.push_back(make_variation(*this, base, x, sign > 0 ? "+T" : "-T", "translucency", delta,
                                           tb.t_reason, st.target_lab, options));
  }
  const Eigen::Map<const Eigen::VectorXd> xv(x.data(), static_cast<Eigen::Index>(x.size()));
  const double length = (s - 1.0) * xv.norm();
  for (const auto& [dir, why, letter] :
       {std::tuple{&tb.s, &tb.s_reason, 'S'}, std::tuple{&tb.r, &tb.r_reason, 'R'}})
    for (int sign : {+1, -1}) {
      std::optional<Eigen::VectorXd> delta;
      std::string reason = *why;
      if (*dir && length > 0)
        delta = **dir * (sign * length);
      else if (*dir)
        reason = "the recipe has no pigments to move";
      st.variations.push_back(make_variation(*this, base, x, std::string(sign > 0 ? "+" : "-") + letter,
                                             "translucency", delta, reason, st.target_lab, options));
    }
  return st;
}

HistoryEntry Editor::history_entry(const RecipeState& state, const std::string& label) {
  HistoryEntry e;
  e.label = label;
  e.recipe = state.recipe;
  e.rho = state.rho;
  e.lab = state.lab;
  e.mean_sigma_t_per_mm = state.mean_sigma_t_per_mm;
  e.profile_r_mm = state.profile_r_mm;
  e.profile = state.profile;
  e.delta_e00_to_target = state.delta_e00_to_target;
  return e;
}

std::string base64(const std::uint8_t* data, std::size_t size) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";  // RFC 4648 §4
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const std::uint32_t b0 = data[i], b1 = i + 1 < size ? data[i + 1] : 0u,
                        b2 = i + 2 < size ? data[i + 2] : 0u;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < size ? kAlphabet[v & 63] : '=';
  }
  return out;
}

namespace {

nlohmann::json lab_json(const color::Lab& l) { return {{"L", l.L}, {"a", l.a}, {"b", l.b}}; }

nlohmann::json srgb_json(const color::SrgbColour& c) {
  return {{"rgb8", c.rgb8}, {"clipped", c.clipped}, {"excess", c.excess}};
}

nlohmann::json image_json(const EdgeImage& img, bool pixels) {
  nlohmann::json j = {{"width_px", img.width_px},
                      {"height_px", img.height_px},
                      {"mm_per_px", img.mm_per_px},
                      {"clipped_columns", img.clipped_columns},
                      {"max_excess", img.max_excess}};
  if (pixels) j["rgb8_base64"] = base64(img.rgb.data.data(), img.rgb.data.size());
  return j;
}

nlohmann::json slab_json(const Slab& s) {
  nlohmann::json bands = nlohmann::json::array();
  for (const auto& b : s.bands)
    bands.push_back({{"centre_nm", b.centre_nm},
                     {"albedo", b.albedo},
                     {"sigma_t_per_mm", b.sigma_t_per_mm},
                     {"rho", b.rho}});
  return {{"thickness_mm", std::isinf(s.thickness_mm) ? nlohmann::json() : nlohmann::json(s.thickness_mm)},
          {"eta", s.eta},
          {"bands", bands}};
}

}  // namespace

nlohmann::json to_json(const RecipeState& s, bool previews) {
  nlohmann::json j = {{"recipe", recipe_json(s.recipe)},
                      {"fractions", s.fractions},
                      {"rho", s.rho},
                      {"lab", lab_json(s.lab)},
                      {"srgb", srgb_json(s.swatch)},
                      {"mean_sigma_t_per_mm", s.mean_sigma_t_per_mm},
                      {"slab", slab_json(s.slab)},
                      {"profile_r_mm", s.profile_r_mm},
                      {"profile", s.profile},
                      {"available", s.available},
                      {"reason", s.reason}};
  j["delta_e00_to_target"] =
      s.delta_e00_to_target ? nlohmann::json(*s.delta_e00_to_target) : nlohmann::json();
  if (s.preview.width_px > 0) j["preview"] = image_json(s.preview, previews);
  return j;
}

nlohmann::json to_json(const EditorState& st, bool previews) {
  nlohmann::json vars = nlohmann::json::array();
  for (const Variation& v : st.variations) {
    nlohmann::json j = {{"name", v.name},
                        {"kind", v.kind},
                        {"available", v.available},
                        {"reason", v.reason},
                        {"delta_fractions", v.delta_fractions}};
    j["state"] = v.state ? to_json(*v.state, previews) : nlohmann::json();
    vars.push_back(std::move(j));
  }
  nlohmann::json j = {
      {"format", "appfab.editor_state"},
      {"version", kEditorStateFormatVersion},
      {"pigments", st.pigments},
      {"band_centres_nm", st.band_centres_nm},
      {"current", to_json(st.current, previews)},
      {"variations", vars},
      {"steps", {{"lab_step", st.options.lab_step}, {"sigma_t_scale", st.options.sigma_t_scale}}},
      {"jacobian",
       {{"finite_difference_step", st.jacobian.step},
        {"rank", st.jacobian.rank},
        {"singular_values",
         {st.jacobian.singular_values[0], st.jacobian.singular_values[1], st.jacobian.singular_values[2]}}}}};
  if (st.target) {
    nlohmann::json t = {{"name", st.target->name},
                        {"rho", st.target->rho},
                        {"lab", lab_json(*st.target_lab)},
                        {"srgb", srgb_json(*st.target_srgb)}};
    if (st.target_preview) t["preview"] = image_json(*st.target_preview, previews);
    j["target"] = t;
  } else {
    j["target"] = nullptr;
  }
  return j;
}

}  // namespace appfab::editor
