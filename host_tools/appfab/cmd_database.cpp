// appfab database design | build | add — the lab's measurement database (spec §3.5.1, §3.9.2):
// design the dilution sets with their weighing plan, build the database from the measured samples
// and the design's concentrations, and add a measured replica with the recipe it was mixed with.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "appfab/core/error.h"
#include "appfab/fit/forward.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/measurement.h"
#include "appfab/recipe/lab_database.h"
#include "cli.h"
#include "numbers.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

void register_database(CLI::App& app, Globals&) {
  auto* db = app.add_subcommand("database", "The measurement database: design (§3.5.1), build, add (§3.9.2)");
  db->require_subcommand(1);

  auto* design = db->add_subcommand(
      "design", "Concentration levels of each dilution set (§3.5.1) and the weighing plan of all samples");
  static std::string d_pigments, d_pilots, d_out, d_recipes_dir, d_text_out;
  static recipe::DesignOptions d_opts;
  static double d_eta = 1.41;
  static bool d_json = false;
  reads(design->add_option("--pigments", d_pigments,
                           "Nominal pigment set (appfab.pigments, e.g. data/pigments/table_3_1.json)"));
  reads(design->add_option("--pilots", d_pilots,
                           "Pilot database (appfab.database: one or two measured samples per pigment)"));
  design->add_option("--thickness-mm", d_opts.thickness_mm, "Sample thickness, mm")->capture_default_str();
  design->add_option("--levels", d_opts.levels, "Samples per colour dilution set")->capture_default_str();
  design->add_option("--white-levels", d_opts.white_levels, "Samples of the white-only set")
      ->capture_default_str();
  design->add_option("--white-fraction", d_opts.white_fraction, "White in every colour set (§3.5.1: 0.05 %)")
      ->capture_default_str();
  design
      ->add_option("--min-distance", d_opts.min_distance, "Lowest level: sum of F from white alone at least")
      ->capture_default_str();
  design
      ->add_option("--min-profile-mm", d_opts.min_profile_mm,
                   "Highest level: measurable profile at least, mm")
      ->capture_default_str();
  design
      ->add_option("--profile-decades", d_opts.profile_decades,
                   "Measurable: within this many decades of the first visible value")
      ->capture_default_str();
  design
      ->add_option("--min-optical-thickness", d_opts.min_optical_thickness, "sigma_t d at least (§3.5.1: 10)")
      ->capture_default_str();
  design->add_option("--sample-g", d_opts.dilution.sample_g, "Cured weight of each sample, grams (§3.8)")
      ->capture_default_str();
  design->add_option("--use", d_opts.use, "Design sets only for these pigments (white's always)")
      ->delimiter(',');
  design->add_option("--eta", d_eta, "Relative refractive index of the cured samples")->capture_default_str();
  writes(design->add_option("--out", d_out, "Write the design (appfab.database_design) here")->required());
  writes_folder(design->add_option("--recipes-dir", d_recipes_dir,
                                   "Also write one recipe (appfab.recipe) per sample into this folder"));
  writes(design->add_option("--text-out", d_text_out, "Also write the printable weighing plan here"));
  add_json_flag(design, d_json);
  design->callback([] {
    if (d_pigments.empty() == d_pilots.empty())
      usage_error(
          "database design needs --pigments (nominal values) or --pilots (pilot measurements), one of them");
    const fit::ForwardModel model = fit::ForwardModel::at_eta(d_eta);
    fit::PigmentSet s;
    std::string source;
    if (!d_pilots.empty()) {
      s = recipe::estimate_from_pilots(read_database(d_pilots), model, nullptr);
      source = "pilots '" + d_pilots + "'";
    } else {
      s = fit::read_pigments(d_pigments);
      source = "nominal '" + d_pigments + "'";
    }
    const recipe::DatabaseDesign d = recipe::design_database(s, model, d_opts, source);
    nlohmann::json doc = recipe::to_json(d);
    if (!d_pilots.empty()) {
      nlohmann::json est;
      fit::to_json(est, s);
      doc["estimated_pigments"] = est;
    }
    OutputFiles written;  // all or nothing
    write_file_atomic(written.file(d_out), doc.dump(2) + "\n");
    if (!d_text_out.empty()) write_file_atomic(written.file(d_text_out), d.plan.to_text());
    if (!d_recipes_dir.empty()) {
      written.folder(d_recipes_dir, "--recipes-dir");
      for (const auto& r : d.recipes())
        recipe::write_recipe(
            written.file((std::filesystem::path(d_recipes_dir) / (r.name + ".json")).string()), r);
    }
    written.commit();
    if (d_json) {
      print_json(doc);
      return;
    }
    std::printf("database design for %s, %g mm samples: %zu samples\n", source.c_str(), d_opts.thickness_mm,
                d.samples.size());
    for (const auto& set : d.sets)
      std::printf("  %-8s %.5f %% .. %.5f %%  (lowest: %s; highest: %s)\n", set.pigment.c_str(),
                  set.lowest * 100, set.highest * 100, set.lowest_reason.c_str(), set.highest_reason.c_str());
    for (const auto& smp : d.samples) {
      std::printf("  %-10s", smp.name.c_str());
      for (const auto& [p, c] : smp.concentrations) std::printf(" %s %.5f %%", p.c_str(), c * 100);
      std::printf("  (sigma_t d >= %.1f, profile %.1f mm", smp.min_optical_thickness, smp.profile_length_mm);
      if (smp.distance_from_white > 0) std::printf(", F from white %.4f", smp.distance_from_white);
      std::printf(")\n");
    }
    std::printf("weighing plan: %zu steps (--text-out for the list)\n", d.plan.steps.size());
  });

  auto* build =
      db->add_subcommand("build", "Build a database from measured samples and their concentrations");
  static std::string b_conc, b_out;
  static std::vector<std::string> b_measurements;
  reads(build
            ->add_option("--concentrations", b_conc,
                         "Concentrations of every sample (appfab.database_design, as database design writes)")
            ->required());
  reads(build
            ->add_option("--measurement", b_measurements,
                         "Measured samples (appfab.measurement; each one's sample name picks its row)")
            ->required()
            ->expected(1, -1));
  writes(build->add_option("--out", b_out, "Database to write (appfab.database)")->required());
  build->callback([] {
    const auto rows = recipe::read_design_samples(b_conc);
    std::vector<Measurement> ms;
    std::vector<std::string> what;
    for (const auto& p : b_measurements) {
      ms.push_back(read_measurement(p));
      what.push_back("measurement '" + p + "'");
    }
    Database out = recipe::build_database(rows, ms, what);
    out.provenance["concentrations"] = b_conc;
    write_database(b_out, out);
    std::printf("wrote %s (%zu samples; %zu of the concentrations file's %zu rows measured)\n", b_out.c_str(),
                out.samples.size(), out.samples.size(), rows.size());
  });

  auto* add = db->add_subcommand("add", "Add a measured sample (a replica) and the recipe it was mixed with");
  static std::string a_db, a_m, a_r, a_out;
  reads(add->add_option("--database", a_db, "Database (appfab.database); rewritten in place unless --out")
            ->required());
  reads(add->add_option("--measurement", a_m, "The sample's measurement (appfab.measurement)")->required());
  reads(add->add_option("--recipe", a_r, "The concentrations it was mixed with (appfab.recipe)")->required());
  writes(add->add_option("--out", a_out, "Write the grown database here instead of replacing --database"));
  add->callback([] {
    const Database in = read_database(a_db);
    const Measurement m = read_measurement(a_m);
    const recipe::Recipe r = recipe::read_recipe(a_r);
    const Database out = recipe::add_sample(in, m, r, "measurement '" + a_m + "'", "recipe '" + a_r + "'");
    const std::string& target = a_out.empty() ? a_db : a_out;
    write_database(target, out);  // atomic: the old file stays whole until the new one is complete
    std::printf("wrote %s (%zu samples; added '%s')\n", target.c_str(), out.samples.size(), m.sample.c_str());
  });
}

}  // namespace
APPFAB_CLI_COMMAND(54, register_database);
}  // namespace appfab::cli
