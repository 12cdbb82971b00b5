// appfab recipe [--local] | recipe predict — pigment recipes for a target (spec §3.5.4, §3.6) and the
// predicted appearance of a recipe before mixing.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <limits>
#include <sstream>

#include "appfab/core/bands.h"
#include "appfab/fit/mixture.h"
#include "appfab/io/measurement.h"
#include "appfab/perceptual/colour_space.h"
#include "appfab/perceptual/recipe.h"
#include "appfab/recipe/recipe.h"
#include "cli.h"
#include "numbers.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

std::vector<double> default_radii(double r_max_mm) {
  std::vector<double> r;
  for (double x = 0.9; x <= r_max_mm + 1e-9; x += 0.1) r.push_back(x);
  return r;
}

nlohmann::json prediction_json(const std::vector<fit::BandPrediction>& bands) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& b : bands)
    j.push_back({{"centre_nm", b.centre_nm},
                 {"albedo", b.albedo},
                 {"sigma_t_per_mm", b.sigma_t_per_mm},
                 {"sigma_s_per_mm", b.sigma_s_per_mm},
                 {"sigma_a_per_mm", b.sigma_a_per_mm},
                 {"rho", b.rho},
                 {"profile", {{"r_mm", b.r_mm}, {"value", b.profile}}}});
  return j;
}

nlohmann::json distance_json(const fit::Distance& d) {
  return {{"total", d.total}, {"rho", d.rho}, {"shape", d.shape}};
}

nlohmann::json perceptual_json(const perceptual::PerceptualDistance& d) {
  return {{"total", d.total}, {"rho_delta_e00", d.rho_delta_e}, {"translucency", d.translucency}};
}

void register_recipe(CLI::App& app, Globals&) {
  auto* sub = app.add_subcommand("recipe", "Compute the pigment recipe that reproduces a target measurement");
  static std::string pigments_path, target_path, database_path, out_path;
  static bool local = false, json = false;
  static fit::MixtureOptions mixture;
  static fit::LocalOptions local_options;
  reads(sub->add_option("--pigments", pigments_path, "Pigment set (appfab.pigments)"));
  reads(sub->add_option("--target", target_path, "Target measurement (appfab.measurement)"));
  sub->add_flag("--local", local, "Local pigment parameters (spec §3.6); needs --database");
  reads(sub->add_option("--database", database_path, "Database (appfab.database) for --local"));
  writes(sub->add_option("--out", out_path, "Write the recipe (appfab.recipe) here"));
  sub->add_option("--max-fraction", mixture.max_fraction, "Largest fraction of any pigment")
      ->capture_default_str();
  sub->add_option("--k-reg", local_options.k_reg, "Local regulariser k_reg (§3.6)")->capture_default_str();
  static double rho_weight = fit::kDefaultRhoWeight;
  sub->add_option("--rho-weight", rho_weight,
                  "Weight of the reflectance term in the fit objective (1 = eq. 3.7 as printed)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  static bool perceptual_flag = false;
  static perceptual::PerceptualOptions perceptual_options;
  sub->add_flag("--perceptual", perceptual_flag,
                "Minimise the perceptual distance F~ (spec §3.10, eq. 3.18-3.20) instead of F");
  sub->add_option("--illuminant", perceptual_options.illuminant,
                  "Illuminant of --perceptual: D65, A or planck:<kelvin>")
      ->capture_default_str();
  sub->add_option("--reflectance-weight", perceptual_options.reflectance_weight,
                  "w_r of eq. 3.19 (--perceptual)")
      ->capture_default_str();
  sub->add_option("--translucency-weight", perceptual_options.translucency_weight,
                  "w_t of eq. 3.19 (--perceptual; the spec's w_t/w_r = 25)")
      ->capture_default_str();
  sub->add_option("--profile-r0-mm", perceptual_options.profile_r0_mm,
                  "Start of eq. 3.20's integral, mm (--perceptual; 0: the occluded first mm extrapolated)")
      ->capture_default_str();
  add_json_flag(sub, json);

  auto* pred = sub->add_subcommand("predict", "Predict the measurement of a recipe (preview before mixing)");
  static std::string p_pigments, p_recipe, p_out;
  static double p_thickness = 0, p_rmax = 12.0, p_eta = 0;
  static bool p_json = false;
  reads(pred->add_option("--pigments", p_pigments, "Pigment set (appfab.pigments)")->required());
  reads(pred->add_option("--recipe", p_recipe, "Recipe (appfab.recipe)")->required());
  pred->add_option("--thickness-mm", p_thickness, "Sample thickness, mm (0 = the recipe's)");
  pred->add_option("--r-max-mm", p_rmax, "Profile up to this radius, mm")->capture_default_str();
  pred->add_option("--eta", p_eta,
                   "Relative refractive index of the sample (0 = the recipe's target's, else 1.41)");
  writes(pred->add_option("--out", p_out, "Write the predicted measurement (appfab.measurement) here"));
  add_json_flag(pred, p_json);
  pred->callback([] {
    const fit::PigmentSet s = fit::read_pigments(p_pigments);
    const recipe::Recipe r = recipe::read_recipe(p_recipe);
    const double d = p_thickness > 0 ? p_thickness : r.thickness_mm;
    require(d > 0, "thickness_mm", d, "must be > 0");
    // ρ and the profile at the sample's index: --eta, else the one the recipe was computed for.
    double eta = p_eta;
    if (eta == 0) {
      const auto it = r.prediction.find("eta");
      eta = it != r.prediction.end() && it->is_number() ? it->get<double>() : 1.41;
    }
    require(std::isfinite(eta) && eta > 1 && eta <= 3, "eta", eta, "must be in (1, 3]");
    const fit::ForwardModel model = fit::ForwardModel::at_eta(eta);
    const auto bands =
        fit::predict(model, s, s.concentration_vector(r.concentrations), d, default_radii(p_rmax));
    Measurement m;
    m.sample = r.name + " (predicted)";
    m.thickness_mm = d;
    m.eta = model.eta;
    for (const auto& b : bands) {
      BandMeasurement bm;
      bm.centre_nm = b.centre_nm;
      bm.rho = b.rho;
      bm.r_mm = b.r_mm;
      bm.profile = b.profile;
      bm.profile_sigma.assign(b.r_mm.size(), 0.0);
      m.bands.push_back(bm);
    }
    m.provenance = {{"predicted",
                     {{"pigments", p_pigments},
                      {"recipe", p_recipe},
                      {"model", "quantized diffusion (eq. 3.1) + rho table (eq. 3.2)"}}}};
    if (!p_out.empty()) write_measurement(p_out, m);
    if (p_json || p_out.empty()) {
      nlohmann::json doc;
      to_json(doc, m);
      print_json(doc);
    } else {
      for (const auto& b : bands)
        std::printf("%6.1f nm: rho %.5f  albedo %.6f  sigma_t %.5g /mm\n", b.centre_nm, b.rho, b.albedo,
                    b.sigma_t_per_mm);
    }
  });

  sub->callback([sub, pred] {
    if (pred->parsed()) return;
    if (pigments_path.empty() || target_path.empty())
      usage_error("recipe needs --pigments and --target (or the 'predict' subcommand)");
    if (local && database_path.empty()) usage_error("recipe: --local needs --database");
    for (const char* name :
         {"--illuminant", "--reflectance-weight", "--translucency-weight", "--profile-r0-mm"})
      if (sub->count(name) > 0 && !perceptual_flag)
        usage_error(std::string("recipe: ") + name + " needs --perceptual");
    // Options and the illuminant are checked before any work.
    if (perceptual_flag) {
      perceptual_options.validate();
      perceptual::check_illuminant(perceptual_options.illuminant);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const fit::PigmentSet s = fit::read_pigments(pigments_path);
    const Measurement target = read_measurement(target_path);
    // The library checks this too (fit/mixture.h); here the message can name both files.
    check_band_centres(s.band_centres_nm, "pigments '" + pigments_path + "'", target.band_centres_nm(),
                       "target '" + target_path + "'");
    fit::ForwardModel model = fit::ForwardModel::at_eta(target.eta);  // ρ at the target's index
    model.rho_weight = rho_weight;
    // No material of this eta reflects more than the rho table's rho at albedo -> 1 and infinite
    // thickness (eq. 3.2); a target above it by more than 5 of its own sigmas has no recipe.
    const double rho_max = model.rho_table->rho(1.0 - 1e-6, std::numeric_limits<double>::infinity());
    for (const auto& b : target.bands)
      if (b.rho > rho_max + 5 * b.rho_sigma + 1e-9) {
        std::ostringstream os;
        os << "target '" << target_path << "' band " << b.centre_nm << " nm: rho = " << b.rho
           << " is above the most a material of eta = " << target.eta << " reflects (" << rho_max
           << ", eq. 3.2 at albedo -> 1, infinite thickness)";
        throw Error(ErrorCode::kInvalidArgument, os.str());
      }
    const fit::MaterialFit tf = fit::fit_material(model, target, fit::SingleFitOptions{});
    const auto bt = fit::band_targets(target, tf);
    const fit::MixtureResult lin = fit::linear_mixture(model, s, tf, bt, mixture);
    fit::MixtureResult result = fit::optimise_mixture(model, s, bt, lin.c, mixture);
    nlohmann::json extra = {{"method", "global (spec §3.5.4)"}};
    fit::PigmentSet used = s;
    if (local) {
      const Database db = read_database(database_path);
      const fit::PreparedDatabase prepared = fit::prepare_database(model, db, fit::SingleFitOptions{});
      local_options.mixture = mixture;
      const fit::LocalResult lr = fit::local_recipe(model, prepared, s, bt, result, local_options);
      extra = {{"method", "local (spec §3.6)"},
               {"rounds", lr.rounds},
               {"distance_per_round", lr.distance_per_round},
               {"score_per_round", lr.score_per_round},
               {"accepted_round", lr.accepted_round},
               {"global_distance", distance_json(result.total)}};
      result = lr.mixture;
      used = lr.pigments;
    }
    extra["rho_weight"] = rho_weight;
    if (perceptual_flag) {
      // eq. 3.18 from the F recipe above (§3.5.4, or §3.6 with --local): LM never ends above its start.
      const perceptual::ColourSpace colour =
          perceptual::colour_space(perceptual_options.illuminant, target.band_centres_nm(), target.eta);
      const perceptual::PerceptualTarget pt =
          perceptual::prepare_target(model, target, tf, colour, perceptual_options);
      const perceptual::PerceptualRecipe pr =
          perceptual::optimise_perceptual(model, used, pt, colour, bt, result.c, mixture, perceptual_options);
      nlohmann::json delta_e = nlohmann::json::object();
      for (const std::string& ill : perceptual::report_illuminants(perceptual_options.illuminant))
        delta_e[ill] = perceptual::rho_delta_e00(
            model, used, pr.c, target, perceptual::colour_space(ill, target.band_centres_nm(), target.eta));
      extra["perceptual"] = {{"illuminant", perceptual_options.illuminant},
                             {"reflectance_weight", perceptual_options.reflectance_weight},
                             {"translucency_weight", perceptual_options.translucency_weight},
                             {"profile_range_mm", pt.range_mm},
                             {"distance", perceptual_json(pr.distance)},
                             {"distance_of_start", perceptual_json(pr.start_distance)},
                             {"start_recipe", result.recipe},
                             {"start_appearance_distance", distance_json(result.total)},
                             {"rho_delta_e00", delta_e},
                             {"iterations", pr.iterations},
                             {"termination", pr.termination}};
      extra["method"] = extra["method"].get<std::string>() + " + perceptual (spec §3.10)";
      result.c = pr.c;
      result.recipe = pr.recipe;
      result.total = pr.appearance;
      result.bands = pr.bands;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    recipe::Recipe r;
    r.name = target.sample;
    r.concentrations = result.recipe;
    r.max_fraction = mixture.max_fraction;
    r.thickness_mm = target.thickness_mm;
    std::vector<double> radii;
    if (!bt.empty()) radii = bt.front().r_mm;
    nlohmann::json per_band = nlohmann::json::array();
    for (const auto& d : result.bands) per_band.push_back(distance_json(d));
    r.prediction = {{"appearance_distance", distance_json(result.total)},
                    {"band_distances", per_band},
                    {"bands", prediction_json(fit::predict(model, used, result.c, target.thickness_mm,
                                                           default_radii(12.0)))},
                    {"eta", target.eta},
                    {"linear_initial_guess", lin.recipe},
                    {"seconds", seconds}};
    r.prediction.update(extra);
    r.provenance = {{"pigments", pigments_path}, {"target", target_path}};
    if (!out_path.empty()) recipe::write_recipe(out_path, r);
    if (json) {
      nlohmann::json doc;
      to_json(doc, r);
      print_json(doc);
      return;
    }
    std::printf("recipe for '%s' (%s), appearance distance %.3e (rho %.3e, shape %.3e), %.2f s\n",
                r.name.c_str(), extra["method"].get<std::string>().c_str(), result.total.total,
                result.total.rho, result.total.shape, seconds);
    if (perceptual_flag) {
      const auto& pj = extra["perceptual"];
      std::printf(
          "perceptual distance F~ %.4g (DE00 of rho %.3f, translucency %.4g) under %s; the F recipe's F~ "
          "%.4g\n",
          pj["distance"]["total"].get<double>(), pj["distance"]["rho_delta_e00"].get<double>(),
          pj["distance"]["translucency"].get<double>(), perceptual_options.illuminant.c_str(),
          pj["distance_of_start"]["total"].get<double>());
      std::printf("DE00 of rho:");
      for (auto it = pj["rho_delta_e00"].begin(); it != pj["rho_delta_e00"].end(); ++it)
        std::printf(" %s %.3f", it.key().c_str(), it.value().get<double>());
      std::printf("\n");
    }
    for (const auto& [p, c] : r.concentrations) std::printf("  %-10s %.5f %%\n", p.c_str(), c * 100);
  });
}

}  // namespace
APPFAB_CLI_COMMAND(50, register_recipe);
}  // namespace appfab::cli
