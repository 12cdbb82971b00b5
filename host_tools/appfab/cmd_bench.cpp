// appfab bench synth | database | validate — the virtual bench: synthetic measurements by Monte Carlo
// (never by the fitter's own model) and the §3.9.1 synthetic study.
#include <cstdio>
#include <iostream>

#include "appfab/core/blocks.h"
#include "appfab/fit/validation.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"
#include "appfab/io/measurement.h"
#include "appfab/recipe/recipe.h"
#include "cli.h"
#include "numbers.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

// A concentrations file: an appfab.recipe, or a plain JSON object {pigment: fraction}.
std::map<std::string, double> read_concentrations(const std::string& path) {
  const auto doc = read_json_file(path);
  if (doc.is_object() && doc.contains("format")) return recipe::read_recipe(path).concentrations;
  if (!doc.is_object())
    throw Error(ErrorCode::kFormat, "'" + path + "': expected {pigment: fraction} or a recipe");
  const JsonField fractions(doc, path);
  std::map<std::string, double> c;
  for (auto it = doc.begin(); it != doc.end(); ++it) c[it.key()] = fractions[it.key()].number();
  return c;
}

std::string fmt_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

fit::PigmentSet pigments_or_table(const std::string& path) {
  return path.empty() ? fit::table_a3_pigments() : fit::read_pigments(path);
}

void add_synth_options(CLI::App* sub, fit::SynthOptions& o) {
  sub->add_option("--photons", o.photons, "Monte Carlo photons per band")->capture_default_str();
  sub->add_option("--seed", o.seed, "Random seed (MC and noise)")->capture_default_str();
  sub->add_option("--threads", o.threads, "MC threads (0 = all; results do not depend on it)");
  sub->add_option("--r-max-mm", o.r_max_mm, "Profile up to this radius, mm")->capture_default_str();
  sub->add_option("--profile-noise", o.profile_noise, "Relative noise per profile sample")
      ->capture_default_str();
  sub->add_option("--rho-noise", o.rho_noise, "Absolute noise on rho")->capture_default_str();
}

void register_bench(CLI::App& app, Globals&) {
  auto* bench = app.add_subcommand("bench", "Virtual bench: Monte Carlo synthetic measurements and studies");
  bench->require_subcommand(1);

  auto* table =
      bench->add_subcommand("table-a3", "Write the spec's Table A.3 synthetic pigments (appfab.pigments)");
  static std::string t_out;
  writes(table->add_option("--out", t_out, "Pigment file to write")->required());
  table->callback([] {
    fit::write_pigments(t_out, fit::table_a3_pigments());
    std::printf("wrote %s\n", t_out.c_str());
  });

  auto* synth =
      bench->add_subcommand("synth", "Synthesise one measurement of a pigment mixture by Monte Carlo");
  static std::string s_pigments, s_conc, s_out;
  static double s_thickness = 30.0;
  static fit::SynthOptions s_opts;
  reads(
      synth->add_option("--pigments", s_pigments, "Pigment set (appfab.pigments; default: spec Table A.3)"));
  reads(synth->add_option("--concentrations", s_conc, "{pigment: fraction} JSON or an appfab.recipe")
            ->required());
  synth->add_option("--thickness-mm", s_thickness, "Sample thickness, mm (inf = semi-infinite)")
      ->capture_default_str();
  writes(synth->add_option("--out", s_out, "Measurement file to write (appfab.measurement)")->required());
  add_synth_options(synth, s_opts);
  synth->callback([] {
    const fit::PigmentSet s = pigments_or_table(s_pigments);
    const auto c = read_concentrations(s_conc);
    const Measurement m = fit::synthesize(s, s.concentration_vector(c), s_thickness, s_conc, s_opts);
    write_measurement(s_out, m);
    for (const auto& b : m.bands)
      std::printf("%6.1f nm: rho %.5f ± %.5f, profile %zu samples %.2f..%.2f mm\n", b.centre_nm, b.rho,
                  b.rho_sigma, b.r_mm.size(), b.r_mm.front(), b.r_mm.back());
  });

  auto* database =
      bench->add_subcommand("database", "Synthesise the §3.5.1 database (21 samples) and targets");
  static std::string d_pigments, d_out, d_targets_dir;
  static int d_targets = 0;
  static double d_thickness = 30.0;
  static fit::SynthOptions d_opts;
  reads(database->add_option("--pigments", d_pigments, "True pigment set (default: spec Table A.3)"));
  writes(database->add_option("--out", d_out, "Database file to write (appfab.database)")->required());
  database->add_option("--targets", d_targets, "Also synthesise this many targets")->capture_default_str();
  writes(database->add_option("--targets-dir", d_targets_dir, "Folder for the target measurements"));
  database->add_option("--thickness-mm", d_thickness, "Sample thickness, mm")->capture_default_str();
  add_synth_options(database, d_opts);
  database->callback([] {
    if (d_targets > 0 && d_targets_dir.empty()) usage_error("bench database: --targets needs --targets-dir");
    require(d_targets >= 0 && d_targets <= 10000, "--targets", d_targets, "must be in [0, 10000]");
    const fit::PigmentSet s = pigments_or_table(d_pigments);
    const Database db = fit::synthesize_database(s, fit::design_database(s), d_thickness, d_opts);
    OutputFiles written;  // the database and its targets, or nothing
    write_database(written.file(d_out), db);
    std::printf("wrote %s (%zu samples)\n", d_out.c_str(), db.samples.size());
    if (d_targets > 0) {
      const auto design = fit::design_targets(s, d_targets, d_opts.seed + 17);
      for (std::size_t t = 0; t < design.size(); ++t) {
        fit::SynthOptions o = d_opts;
        o.seed = d_opts.seed * 104729ULL + 1000 + t;
        const Measurement m = fit::synthesize(s, s.concentration_vector(design[t].concentrations),
                                              d_thickness, design[t].name, o);
        const std::string path = d_targets_dir + "/" + design[t].name + ".json";
        write_measurement(written.file(path), m);
        std::printf("wrote %s\n", path.c_str());
      }
    }
    written.commit();
  });

  auto* validate =
      bench->add_subcommand("validate", "Run the §3.9.1 synthetic study; table and plot into a folder");
  static std::string v_out = "docs";
  static fit::StudyOptions v_opts;
  static bool v_no_local = false;
  writes(validate->add_option("--out", v_out, "Folder for fit_validation.md / .svg / .json")
             ->capture_default_str());
  validate->add_option("--targets", v_opts.targets, "Number of targets")->capture_default_str();
  validate->add_flag("--no-local", v_no_local, "Skip the local method");
  validate
      ->add_option("--local-rounds", v_opts.local_options.max_iterations, "Local rounds (§3.6: at most 5)")
      ->capture_default_str();
  validate
      ->add_option("--local-lm-iterations", v_opts.local_options.pigment_fit.max_iterations,
                   "Levenberg-Marquardt iterations per local pigment fit")
      ->capture_default_str();
  validate
      ->add_option("--rho-weight", v_opts.rho_weight,
                   "Weight of the reflectance term in every fit (1 = eq. 3.7 as printed)")
      ->capture_default_str();
  validate
      ->add_option("--target-photons", v_opts.target_photons,
                   "Photons per band of targets and replicas (0 = --photons)")
      ->capture_default_str();
  validate
      ->add_option("--scattering-prior", v_opts.pigment_fit.scattering_prior,
                   "Ridge lambda on the colour pigments' sigma_s (0 = none)")
      ->capture_default_str();
  static bool v_no_replica = false;
  validate->add_flag("--no-replica-in-database", v_no_replica,
                     "Local method on the database alone (without each target's global replica)");
  add_synth_options(validate, v_opts.synth);
  validate->callback([] {
    v_opts.local = !v_no_local;
    v_opts.local_adds_global_replica = !v_no_replica;
    const BlockExecutor& executor = process_executor();  // this process, or the MPI job (--mpi)
    v_opts.executor = &executor;
    OutputFiles written;  // a folder this run creates goes again should it fail (the lead's alone)
    executor.on_lead([&] {
      written.folder(v_out, "--out");
      return std::string();
    });
    const fit::StudyResult r = fit::run_study(fit::table_a3_pigments(), v_opts);
    char rho_weight[32];
    std::snprintf(rho_weight, sizeof rho_weight, "%g", v_opts.rho_weight);
    std::string command =
        "appfab bench validate --photons " + std::to_string(v_opts.synth.photons) + " --targets " +
        std::to_string(v_opts.targets) + " --seed " + std::to_string(v_opts.synth.seed) + " --local-rounds " +
        std::to_string(v_opts.local_options.max_iterations) + " --local-lm-iterations " +
        std::to_string(v_opts.local_options.pigment_fit.max_iterations) + " --rho-weight " + rho_weight +
        (v_no_local ? " --no-local" : "") +
        (v_opts.target_photons ? " --target-photons " + std::to_string(v_opts.target_photons) : "") +
        " --scattering-prior " + fmt_g(v_opts.pigment_fit.scattering_prior) +
        (v_no_replica ? " --no-replica-in-database" : "");
    executor.on_lead([&] {  // the lead process alone writes the report, once every block is in
      fit::write_study_report(r, v_opts, v_out, command);
      written.commit();
      std::cout << read_file(v_out + "/fit_validation.md");
      return std::string();
    });
  });
}

}  // namespace
APPFAB_CLI_COMMAND(70, register_bench);
}  // namespace appfab::cli
