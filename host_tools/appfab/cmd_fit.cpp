// appfab fit material | pigments — single-material fits (§3.5.2) and global pigment parameters (§3.5.3).
#include <cmath>
#include <cstdio>
#include <iostream>

#include "appfab/fit/global.h"
#include "appfab/io/measurement.h"
#include "cli.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json band_fit_json(const fit::BandFit& b) {
  return {{"centre_nm", b.centre_nm},
          {"albedo", b.albedo},
          {"sigma_t_per_mm", b.sigma_t_per_mm},
          {"sigma_s_per_mm", b.sigma_s_per_mm()},
          {"sigma_a_per_mm", b.sigma_a_per_mm()},
          {"albedo_sigma", finite_or_null(b.albedo_sigma)},
          {"one_minus_albedo_rel_sigma", finite_or_null(b.albedo_sigma / (1 - b.albedo))},
          {"sigma_t_sigma_per_mm", finite_or_null(b.sigma_t_sigma_per_mm)},
          {"initial_albedo", b.initial_albedo},
          {"initial_sigma_t_per_mm", b.initial_sigma_t_per_mm},
          {"residual", {{"total", b.residual.total}, {"rho", b.residual.rho}, {"shape", b.residual.shape}}},
          {"fit_range_mm", {b.range_mm[0], b.range_mm[1]}},
          {"fit_range_found", b.range_found},  // false: the line rule was not met (optics/fit_range.h)
          {"iterations", b.iterations},
          {"termination", b.termination}};
}

void register_fit(CLI::App& app, Globals&) {
  auto* fit = app.add_subcommand("fit", "Fit the scattering model to measurements (spec §3.5.2, §3.5.3)");
  fit->require_subcommand(1);

  auto* material = fit->add_subcommand("material", "Fit albedo and extinction per band to one measurement");
  static std::string measurement_path;
  static bool material_json = false;
  reads(material->add_option("--measurement", measurement_path, "Measurement file (appfab.measurement)"))
      ->required();
  static double rho_weight = fit::kDefaultRhoWeight;
  auto add_rho_weight = [](CLI::App* sub) {
    sub->add_option("--rho-weight", rho_weight,
                    "Weight of the reflectance term in the fit objective (1 = eq. 3.7 as printed)")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
  };
  add_rho_weight(material);
  add_json_flag(material, material_json);
  material->callback([] {
    const Measurement m = read_measurement(measurement_path);
    fit::ForwardModel model = fit::ForwardModel::at_eta(m.eta);  // ρ at the measurement's index
    model.rho_weight = rho_weight;
    const fit::MaterialFit f = fit::fit_material(model, m, fit::SingleFitOptions{});
    if (material_json) {
      nlohmann::json doc = {{"sample", f.sample}, {"bands", nlohmann::json::array()}};
      for (const auto& b : f.bands) doc["bands"].push_back(band_fit_json(b));
      print_json(doc);
      return;
    }
    std::printf("%s (d = %g mm)\n%8s %10s %12s %12s %12s %12s %16s\n", f.sample.c_str(), f.thickness_mm,
                "band_nm", "albedo", "sigma_t/mm", "sigma_s/mm", "sigma_a/mm", "residual F", "fit range mm");
    for (const auto& b : f.bands)
      std::printf("%8.1f %10.6f %12.5g %12.5g %12.5g %12.3e   [%5.2f, %5.2f]\n", b.centre_nm, b.albedo,
                  b.sigma_t_per_mm, b.sigma_s_per_mm(), b.sigma_a_per_mm(), b.residual.total, b.range_mm[0],
                  b.range_mm[1]);
  });

  auto* pigments = fit->add_subcommand("pigments", "Estimate global pigment parameters from a database");
  static std::string database_path, out_path;
  static bool pigments_json = false;
  static fit::PigmentFitOptions options;
  reads(pigments->add_option("--database", database_path, "Database file (appfab.database)")->required());
  writes(pigments->add_option("--out", out_path, "Write the pigment set (appfab.pigments) here")->required());
  pigments->add_option("--threads", options.threads, "Threads (bands and samples in parallel)")
      ->capture_default_str();
  add_rho_weight(pigments);
  pigments->add_flag(
      "--no-joint-refine", [](std::int64_t) { options.joint_refine = false; },
      "Stop after the staged fits of §3.5.3");
  add_json_flag(pigments, pigments_json);
  pigments->callback([] {
    const Database db = read_database(database_path);
    // One index for the database (prepare_database names a sample of another eta).
    fit::ForwardModel model = fit::ForwardModel::at_eta(db.samples.front().measurement.eta);
    model.rho_weight = rho_weight;
    fit::SingleFitOptions single;
    single.threads = options.threads;
    const fit::PreparedDatabase prepared = fit::prepare_database(model, db, single);
    fit::PigmentFitSummary summary;
    fit::PigmentSet set = fit::fit_global_pigments(model, prepared, options, &summary);
    nlohmann::json samples = nlohmann::json::array();
    for (std::size_t m = 0; m < prepared.num_samples(); ++m) {
      nlohmann::json s = {{"name", prepared.names[m]}, {"bands", nlohmann::json::array()}};
      for (std::size_t b = 0; b < prepared.band_centres_nm.size(); ++b)
        s["bands"].push_back({{"residual_global", summary.residuals[m][b].total},
                              {"z", prepared.z[m][b]},
                              {"single", band_fit_json(prepared.singles[m].bands[b])}});
      samples.push_back(std::move(s));
    }
    set.diagnostics = {{"database", database_path},
                       {"method", "spec §3.5.3 staged global fit (eq. 3.13), z-weighted (eq. 3.10)"},
                       {"iterations_per_band", summary.iterations},
                       {"samples", samples}};
    fit::write_pigments(out_path, set);
    if (pigments_json) {
      nlohmann::json doc;
      to_json(doc, set);
      print_json(doc);
      return;
    }
    std::printf("%-10s", "pigment");
    for (double c : set.band_centres_nm) std::printf(" sigma_s@%-5.0f sigma_a@%-5.0f", c, c);
    std::printf("\n");
    for (std::size_t p = 0; p < set.components.size(); ++p) {
      std::printf("%-10s", set.components[p].c_str());
      for (std::size_t b = 0; b < set.num_bands(); ++b)
        std::printf(" %13.5g %13.5g", set.sigma_s_per_mm[p][b], set.sigma_a_per_mm[p][b]);
      std::printf("\n");
    }
    std::printf("wrote %s\n", out_path.c_str());
  });
}

}  // namespace
APPFAB_CLI_COMMAND(40, register_fit);
}  // namespace appfab::cli
