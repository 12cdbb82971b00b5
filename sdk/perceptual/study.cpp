// The §3.9.1 synthetic targets under the §3.5.4 and the perceptual (§3.10) recipe.
#include "appfab/perceptual/study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <sstream>

#include "appfab/core/paths.h"
#include "appfab/core/progress.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/png.h"
#include "appfab/perceptual/colour_space.h"
#include "appfab/perceptual/recipe.h"

namespace appfab::perceptual {
namespace {

double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::vector<double> rho_of(const Measurement& m) {
  std::vector<double> r;
  for (const auto& b : m.bands) r.push_back(b.rho);
  return r;
}

}  // namespace

void StudyOptions::validate() const {
  synth.validate();
  require(targets >= 1 && targets <= 1000, "targets", targets, "must be in [1, 1000]");
  require(thickness_mm > 0, "thickness_mm", thickness_mm, "must be > 0");
  require(std::isfinite(rho_weight) && rho_weight > 0, "rho_weight", rho_weight, "must be > 0");
  single.validate();
  pigment_fit.validate();
  mixture.validate();
  perceptual.validate();
  check_illuminant(perceptual.illuminant);
}

StudyResult run_study(const fit::PigmentSet& truth, const StudyOptions& o) {
  o.validate();
  truth.validate();
  const auto study_t0 = std::chrono::steady_clock::now();
  StudyResult out;
  out.truth = truth;
  out.illuminants = report_illuminants(o.perceptual.illuminant);
  fit::ForwardModel model = fit::ForwardModel::at_eta(o.synth.eta);
  model.rho_weight = o.rho_weight;

  // The database and the targets, as fit::run_study makes them (the same seeds).
  const Database db = fit::synthesize_database(truth, fit::design_database(truth), o.thickness_mm, o.synth);
  const auto design = fit::design_targets(truth, o.targets, o.synth.seed + 17);
  std::vector<Measurement> targets;
  {
    Progress progress("synthesising targets (MC)", design.size());
    for (std::size_t t = 0; t < design.size(); ++t) {
      fit::SynthOptions so = o.synth;
      so.seed = o.synth.seed * 104729ULL + 1000 + t;
      targets.push_back(fit::synthesize(truth, truth.concentration_vector(design[t].concentrations),
                                        o.thickness_mm, design[t].name, so));
      progress.advance();
    }
    progress.finish();
  }
  const fit::PreparedDatabase prepared = fit::prepare_database(model, db, o.single);
  out.estimated = fit::fit_global_pigments(model, prepared, o.pigment_fit);

  const ColourSpace colour = colour_space(o.perceptual.illuminant, truth.band_centres_nm, o.synth.eta);
  std::map<std::string, ColourSpace> report;
  for (const auto& ill : out.illuminants)
    report.emplace(ill, colour_space(ill, truth.band_centres_nm, o.synth.eta));

  Progress progress("global and perceptual recipes, replicas", targets.size());
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const Measurement& tm = targets[t];
    TargetOutcome to;
    to.name = tm.sample;
    to.truth = design[t].concentrations;
    to.rho = rho_of(tm);
    auto t0 = std::chrono::steady_clock::now();
    double cpu0 = cpu_now();
    const fit::MaterialFit tf = fit::fit_material(model, tm, o.single);
    const auto bt = fit::band_targets(tm, tf);
    const fit::MixtureResult lin = fit::linear_mixture(model, out.estimated, tf, bt, o.mixture);
    const fit::MixtureResult global = fit::optimise_mixture(model, out.estimated, bt, lin.c, o.mixture);
    to.global.seconds = seconds_since(t0);
    to.global.cpu_seconds = cpu_now() - cpu0;
    t0 = std::chrono::steady_clock::now();
    cpu0 = cpu_now();
    const PerceptualTarget pt = prepare_target(model, tm, tf, colour, o.perceptual);
    const PerceptualRecipe pr =
        optimise_perceptual(model, out.estimated, pt, colour, bt, global.c, o.mixture, o.perceptual);
    // The perceptual recipe's time includes the §3.5.4 recipe it starts from.
    to.perceptual.seconds = to.global.seconds + seconds_since(t0);
    to.perceptual.cpu_seconds = to.global.cpu_seconds + cpu_now() - cpu0;

    auto assess = [&](RecipeOutcome& ro, const std::map<std::string, double>& recipe,
                      const std::vector<double>& c, const fit::Distance& f, std::uint64_t salt) {
      ro.recipe = recipe;
      ro.predicted = perceptual_distance(model, pt, colour, o.perceptual, out.estimated, c);
      ro.predicted_f = f;
      fit::SynthOptions so = o.synth;
      so.seed = o.synth.seed * 15485863ULL + 100000 * salt + t;
      const Measurement rep = fit::synthesize(truth, truth.concentration_vector(recipe), o.thickness_mm,
                                              tm.sample + "-replica", so);
      ro.replica_rho = rho_of(rep);
      const fit::MaterialFit rf = fit::fit_material(model, rep, o.single);
      std::vector<double> albedo, sigma_t;
      for (const auto& b : rf.bands) albedo.push_back(b.albedo), sigma_t.push_back(b.sigma_t_per_mm);
      ro.measured = perceptual_distance(model, pt, colour, o.perceptual, albedo, sigma_t);
      for (const auto& [ill, cs] : report)
        ro.rho_delta_e00[ill] = cs.delta_e(cs.to_lab(ro.replica_rho), cs.to_lab(to.rho));
    };
    assess(to.global, global.recipe, global.c, global.total, 2);
    assess(to.perceptual, pr.recipe, pr.c, pr.appearance, 4);
    out.targets.push_back(std::move(to));
    progress.advance();
  }
  progress.finish();
  out.total_seconds = seconds_since(study_t0);
  return out;
}

void write_study_report(const StudyResult& r, const StudyOptions& o, const std::string& folder,
                        const std::string& command) {
  make_directories(folder, "study report folder");
  const std::string& chosen = o.perceptual.illuminant;
  const double n = static_cast<double>(r.targets.size());
  auto mean = [&](auto get) {
    double s = 0;
    for (const auto& t : r.targets) s += get(t);
    return s / n;
  };
  int not_worse = 0;
  for (const auto& t : r.targets) not_worse += t.perceptual.predicted.total <= t.global.predicted.total;

  std::ostringstream md;
  md << "# Perceptual recipes on the synthetic study's targets (spec §3.10, eq. 3.18–3.20)\n\n"
     << "Generated by `" << command << "`. The targets, database and pigment estimate are those of "
     << "`appfab bench validate` with the same photons and seed (spec Table A.3 pigments, "
     << r.truth.num_bands() << " bands, " << o.synth.photons << " MC photons per band, thickness "
     << o.thickness_mm << " mm, " << r.targets.size() << " targets). Per target: the §3.5.4 recipe "
     << "(LM on F, eq. 3.14) and the perceptual recipe (LM on F̃ from it, eq. 3.18) under " << chosen
     << ", w_r = " << o.perceptual.reflectance_weight << ", w_t = " << o.perceptual.translucency_weight
     << "; Ẽ integrated over the extrapolated profiles from " << o.perceptual.profile_r0_mm << " mm to "
     << (o.perceptual.profile_r1_mm > 0 ? fmt("%g mm", o.perceptual.profile_r1_mm)
                                        : std::string("the end of the target's fit range"))
     << ". *Predicted*: the recipe's prediction under the estimated pigments (what the optimisers "
        "minimise). *Measured*: the replica made with the true pigments and measured by MC like the "
        "target (F̃ between the two measurements, each extrapolated by its own unconstrained fit; "
        "ΔE00 of the measured ρ̄).\n\n";
  md << "F̃ (predicted) of the perceptual recipe ≤ that of the §3.5.4 recipe on " << not_worse << " of "
     << r.targets.size() << " targets.\n\n";
  md << "| method | F̃ predicted (mean) | F̃ measured (mean) | F predicted (mean) |";
  for (const auto& ill : r.illuminants) md << " ΔE00 ρ̄ " << ill << " (mean) |";
  md << " time per recipe, wall (s) | CPU (s) |\n|---|---|---|---|";
  for (std::size_t i = 0; i < r.illuminants.size(); ++i) md << "---|";
  md << "---|---|\n";
  auto row = [&](const char* name, auto pick) {
    md << "| " << name << " | " << fmt("%.4g", mean([&](const auto& t) { return pick(t).predicted.total; }))
       << " | " << fmt("%.4g", mean([&](const auto& t) { return pick(t).measured.total; })) << " | "
       << fmt("%.5f", mean([&](const auto& t) { return pick(t).predicted_f.total; })) << " |";
    for (const auto& ill : r.illuminants)
      md << " " << fmt("%.3f", mean([&](const auto& t) { return pick(t).rho_delta_e00.at(ill); })) << " |";
    md << " " << fmt("%.3f", mean([&](const auto& t) { return pick(t).seconds; })) << " | "
       << fmt("%.3f", mean([&](const auto& t) { return pick(t).cpu_seconds; })) << " |\n";
  };
  row("§3.5.4 (F)", [](const TargetOutcome& t) -> const RecipeOutcome& { return t.global; });
  row("perceptual (F̃)", [](const TargetOutcome& t) -> const RecipeOutcome& { return t.perceptual; });
  md << "\n## Per target\n\nF̃ predicted and measured, and ΔE00 of the replica's measured ρ̄ against the "
        "target's, §3.5.4 → perceptual.\n\n| target | F̃ predicted | F̃ measured |";
  for (const auto& ill : r.illuminants) md << " ΔE00 ρ̄ " << ill << " |";
  md << "\n|---|---|---|";
  for (std::size_t i = 0; i < r.illuminants.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& t : r.targets) {
    md << "| " << t.name << " | " << fmt("%.4g", t.global.predicted.total) << " → "
       << fmt("%.4g", t.perceptual.predicted.total) << " | " << fmt("%.4g", t.global.measured.total) << " → "
       << fmt("%.4g", t.perceptual.measured.total) << " |";
    for (const auto& ill : r.illuminants)
      md << " " << fmt("%.3f", t.global.rho_delta_e00.at(ill)) << " → "
         << fmt("%.3f", t.perceptual.rho_delta_e00.at(ill)) << " |";
    md << "\n";
  }
  md << "\nWhole study " << fmt("%.0f", r.total_seconds) << " s wall.\n\n"
     << "perceptual_swatches.png: one row per target — target | §3.5.4 replica | perceptual replica, "
        "the measured ρ̄ as sRGB under "
     << chosen << " (adapted to D65 for display).\n";
  write_file_atomic((std::filesystem::path(folder) / "perceptual.md").string(), md.str());

  // The swatches: 3 columns of 64 × 48 px with 8 px gaps, one row per target.
  const ColourSpace colour = colour_space(chosen, r.truth.band_centres_nm, o.synth.eta);
  require(static_cast<bool>(colour.to_srgb), "perceptual study: the colour space has no sRGB conversion");
  const int sw = 64, sh = 48, gap = 8;
  const int rows = static_cast<int>(r.targets.size());
  ImageF img(3 * sw + 4 * gap, rows * (sh + gap) + gap, 3, 1.0f);
  auto fill = [&](int col, int line, const std::vector<double>& rho) {
    const auto rgb = colour.to_srgb(rho);
    const int x0 = gap + col * (sw + gap), y0 = gap + line * (sh + gap);
    for (int y = y0; y < y0 + sh; ++y)
      for (int x = x0; x < x0 + sw; ++x)
        for (int c = 0; c < 3; ++c) img.at(x, y, c) = static_cast<float>(rgb[c]);
  };
  for (int i = 0; i < rows; ++i) {
    const auto& t = r.targets[static_cast<std::size_t>(i)];
    fill(0, i, t.rho);
    fill(1, i, t.global.replica_rho);
    fill(2, i, t.perceptual.replica_rho);
  }
  write_png((std::filesystem::path(folder) / "perceptual_swatches.png").string(), img);
}

}  // namespace appfab::perceptual
