// appfab bench perceptual — the §3.9.1 synthetic targets under the §3.5.4 and the perceptual (§3.10)
// recipe: a table (perceptual.md) and swatches (perceptual_swatches.png) into a folder. It joins the
// `bench` noun that cmd_bench.cpp registers (order 70), so it registers after it.
#include <cstdio>
#include <iostream>

#include "appfab/io/atomic_file.h"
#include "appfab/perceptual/study.h"
#include "cli.h"
#include "numbers.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

void register_bench_perceptual(CLI::App& app, Globals&) {
  CLI::App* bench = app.get_subcommand("bench");
  auto* sub = bench->add_subcommand(
      "perceptual",
      "Perceptual recipes (§3.10) on the §3.9.1 synthetic targets; table and swatches into a folder");
  static std::string out = "docs";
  static perceptual::StudyOptions o;
  writes(sub->add_option("--out", out, "Folder for perceptual.md / perceptual_swatches.png")
             ->capture_default_str());
  sub->add_option("--targets", o.targets, "Number of targets")->capture_default_str();
  sub->add_option("--photons", o.synth.photons, "Monte Carlo photons per band")->capture_default_str();
  sub->add_option("--seed", o.synth.seed, "Random seed (MC and noise)")->capture_default_str();
  sub->add_option("--threads", o.synth.threads, "MC threads (0 = all; results do not depend on it)");
  sub->add_option("--rho-weight", o.rho_weight, "Weight of the reflectance term in the F fits")
      ->capture_default_str();
  sub->add_option("--illuminant", o.perceptual.illuminant, "Illuminant of F~: D65, A or planck:<kelvin>")
      ->capture_default_str();
  sub->add_option("--reflectance-weight", o.perceptual.reflectance_weight, "w_r of eq. 3.19")
      ->capture_default_str();
  sub->add_option("--translucency-weight", o.perceptual.translucency_weight, "w_t of eq. 3.19")
      ->capture_default_str();
  sub->add_option("--profile-r0-mm", o.perceptual.profile_r0_mm,
                  "Start of eq. 3.20's integral, mm (0: the occluded first mm extrapolated)")
      ->capture_default_str();
  sub->callback([] {
    o.validate();  // before the folder is made
    OutputFiles written;
    written.folder(out, "--out");
    const perceptual::StudyResult r = perceptual::run_study(fit::table_a3_pigments(), o);
    char weights[160];
    std::snprintf(weights, sizeof weights,
                  " --rho-weight %g --reflectance-weight %g --translucency-weight %g --profile-r0-mm %g",
                  o.rho_weight, o.perceptual.reflectance_weight, o.perceptual.translucency_weight,
                  o.perceptual.profile_r0_mm);
    const std::string command = "appfab bench perceptual --photons " + std::to_string(o.synth.photons) +
                                " --targets " + std::to_string(o.targets) + " --seed " +
                                std::to_string(o.synth.seed) + " --illuminant " + o.perceptual.illuminant +
                                weights;
    perceptual::write_study_report(r, o, out, command);
    written.commit();
    std::cout << read_file(out + "/perceptual.md");
  });
}

}  // namespace
APPFAB_CLI_COMMAND(71, register_bench_perceptual);  // after `bench` (70)
}  // namespace appfab::cli
