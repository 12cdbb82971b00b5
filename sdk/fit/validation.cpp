// The §3.9.1 synthetic study (spec §3.9.1, Fig. 3.10/3.11) on Monte Carlo measurements.
#include "appfab/fit/validation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <sstream>

#include "appfab/core/blocks.h"
#include "appfab/core/paths.h"
#include "appfab/core/progress.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/plot.h"
#include "appfab/optics/mc.h"

namespace appfab::fit {
namespace {

double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }  // process, all threads

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), at);
  const std::size_t i = static_cast<std::size_t>(it - x.begin()) - 1;
  const double t = (at - x[i]) / (x[i + 1] - x[i]);
  return y[i] + t * (y[i + 1] - y[i]);
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// A target's outcome as JSON and back, bit-exact (nlohmann writes the shortest text that reads back to
// the same double; a NaN, written as null, reads back as NaN).
double number_of(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

nlohmann::json distance_json(const Distance& d) { return {d.total, d.rho, d.shape}; }
Distance distance_from_json(const nlohmann::json& j) {
  return {number_of(j[0]), number_of(j[1]), number_of(j[2])};
}

nlohmann::json method_json(const MethodOutcome& m) {
  return {{"recipe", m.recipe},
          {"errors", {m.rho_error_measured, m.rho_error_exact, m.mfp_error}},
          {"distance", distance_json(m.distance)},
          {"predicted", distance_json(m.predicted)},
          {"seconds", {m.seconds, m.cpu_seconds}}};
}

MethodOutcome method_from_json(const nlohmann::json& j) {
  MethodOutcome m;
  for (const auto& [k, v] : j["recipe"].items()) m.recipe[k] = number_of(v);
  m.rho_error_measured = number_of(j["errors"][0]);
  m.rho_error_exact = number_of(j["errors"][1]);
  m.mfp_error = number_of(j["errors"][2]);
  m.distance = distance_from_json(j["distance"]);
  m.predicted = distance_from_json(j["predicted"]);
  m.seconds = number_of(j["seconds"][0]);
  m.cpu_seconds = number_of(j["seconds"][1]);
  return m;
}

nlohmann::json outcome_json(const TargetOutcome& t) {
  return {{"name", t.name},
          {"target_rho_noise", t.target_rho_noise},
          {"local_accepted_round", t.local_accepted_round},
          {"truth", t.truth},
          {"naive", method_json(t.naive)},
          {"global", method_json(t.global)},
          {"local", method_json(t.local)}};
}

TargetOutcome outcome_from_json(const nlohmann::json& j) {
  TargetOutcome t;
  t.name = j["name"].get<std::string>();
  t.target_rho_noise = number_of(j["target_rho_noise"]);
  t.local_accepted_round = j["local_accepted_round"].get<int>();
  for (const auto& [k, v] : j["truth"].items()) t.truth[k] = number_of(v);
  t.naive = method_from_json(j["naive"]);
  t.global = method_from_json(j["global"]);
  t.local = method_from_json(j["local"]);
  return t;
}

}  // namespace

void StudyOptions::validate() const {
  synth.validate();
  require(targets >= 1 && targets <= 1000, "targets", targets, "must be in [1, 1000]");
  require(thickness_mm > 0, "thickness_mm", thickness_mm, "must be > 0");
  require(std::isfinite(rho_weight) && rho_weight > 0, "rho_weight", rho_weight, "must be > 0");
  require(target_photons == 0 || (target_photons >= 1000 && target_photons <= optics::kMaxMcPhotons),
          "target_photons", target_photons, "must be 0 (the database's) or in [1000, 1e10]");
  single.validate();
  pigment_fit.validate();
  local_options.validate();
  mixture.validate();
}

Distance measured_distance(const BandTarget& a, const BandMeasurement& b) {
  Distance d;
  d.rho = (b.rho - a.rho) * (b.rho - a.rho);
  if (!a.r_mm.empty()) {
    std::vector<double> v(a.r_mm.size());
    double mu = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      v[i] = std::max(0.0, interpolate(b.r_mm, b.profile, a.r_mm[i]));
      mu += a.weight[i] * v[i];
    }
    // A replica with no light in the target's fit range (too dark, or MC noise) gets the distance of a
    // zero profile, Σ w (R̄/μ')^(2/3), instead of an error.
    for (std::size_t i = 0; i < v.size(); ++i) {
      const double e = (mu > 0 ? std::cbrt(v[i] / mu) : 0.0) - a.target_cbrt[i];
      d.shape += a.weight[i] * e * e;  // eq. 3.9
    }
  }
  d.total = d.rho + d.shape;
  return d;
}

StudyResult run_study(const PigmentSet& truth, const StudyOptions& o) {
  o.validate();
  truth.validate();
  StudyResult out;
  out.truth = truth;
  ForwardModel model = ForwardModel::at_eta(o.synth.eta);
  model.rho_weight = o.rho_weight;
  const auto study_t0 = std::chrono::steady_clock::now();

  // 1. The database and the targets, measured by MC.
  auto t0 = std::chrono::steady_clock::now();
  const auto design = design_database(truth);
  const BlockExecutor& executor = o.executor ? *o.executor : local_executor();
  const Database db = synthesize_database(truth, design, o.thickness_mm, o.synth, &executor);
  const auto target_design = design_targets(truth, o.targets, o.synth.seed + 17);
  std::vector<Measurement> targets;
  {
    Progress progress("synthesising targets (MC)", target_design.size());
    // One block per target (core/blocks.h), its measurement as JSON (doubles read back exactly).
    const auto measured = executor.run(
        target_design.size(), 1,
        [&](std::size_t t) {
          SynthOptions so = o.synth;
          if (o.target_photons > 0) so.photons = o.target_photons;
          so.seed = o.synth.seed * 104729ULL + 1000 + t;
          return nlohmann::json(synthesize(truth, truth.concentration_vector(target_design[t].concentrations),
                                           o.thickness_mm, target_design[t].name, so))
              .dump();
        },
        &progress);
    for (const std::string& m : measured) targets.push_back(nlohmann::json::parse(m).get<Measurement>());
    progress.finish();
  }
  out.synth_seconds = seconds_since(t0);
  out.database_samples = static_cast<int>(db.samples.size());

  // 2. Pigment parameters from the database alone.
  t0 = std::chrono::steady_clock::now();
  const double pigment_cpu0 = cpu_now();
  const PreparedDatabase prepared = prepare_database(model, db, o.single);
  out.estimated = fit_global_pigments(model, prepared, o.pigment_fit, &out.pigment_summary);
  out.pigment_seconds = seconds_since(t0);
  out.pigment_cpu_seconds = cpu_now() - pigment_cpu0;

  // 3. Recipes, replicas (true pigments, MC), errors.
  // One block per target: its fits, recipes and replicas depend on the target and the estimated
  // pigments alone, so any process can make them; the outcome travels as JSON (core/blocks.h).
  Progress progress("recipes and replicas", target_design.size());
  auto one_target = [&](std::size_t t) {
    const Measurement& tm = targets[t];
    TargetOutcome to;
    to.name = tm.sample;
    to.truth = target_design[t].concentrations;
    const auto tc = truth.concentration_vector(to.truth);
    auto t1 = std::chrono::steady_clock::now();
    const double cpu1 = cpu_now();
    const MaterialFit fit = fit_material(model, tm, o.single);
    const auto bt = band_targets(tm, fit);
    const MixtureResult naive = linear_mixture(model, out.estimated, fit, bt, o.mixture);
    const double naive_seconds = seconds_since(t1), naive_cpu = cpu_now() - cpu1;
    const MixtureResult global = optimise_mixture(model, out.estimated, bt, naive.c, o.mixture);
    const double global_seconds = seconds_since(t1), global_cpu = cpu_now() - cpu1;
    for (std::size_t b = 0; b < tm.bands.size(); ++b) {
      const MixedParameters pt = truth.mix(tc, b);
      const double exact = model.rho(pt.albedo(), pt.sigma_t_per_mm(), o.thickness_mm);
      to.target_rho_noise += std::abs(tm.bands[b].rho - exact) / exact / static_cast<double>(tm.bands.size());
    }
    // The replica of a recipe: made with the TRUE pigments, measured like the target.
    auto replica = [&](const MixtureResult& r, std::uint64_t salt) {
      SynthOptions so = o.synth;
      if (o.target_photons > 0) so.photons = o.target_photons;
      so.seed = o.synth.seed * 15485863ULL + 100000 * salt + t;
      return synthesize(truth, truth.concentration_vector(r.recipe), o.thickness_mm, tm.sample + "-replica",
                        so);
    };
    const Measurement global_replica = replica(global, 2);
    MixtureResult local = global;
    double local_seconds = 0, local_cpu = 0;
    if (o.local) {
      auto t2 = std::chrono::steady_clock::now();
      const double cpu2 = cpu_now();
      // §3.9.2: the local database holds the global replica too (its recipe's concentrations).
      const PreparedDatabase local_db =
          o.local_adds_global_replica
              ? with_sample(model, prepared, global_replica, tm.sample + "-global-replica", "replica",
                            out.estimated.concentration_vector(global.recipe), o.single)
              : prepared;
      const LocalResult lr = local_recipe(model, local_db, out.estimated, bt, global, o.local_options);
      local = lr.mixture;
      to.local_accepted_round = lr.accepted_round;
      local_seconds = global_seconds + seconds_since(t2);
      local_cpu = global_cpu + cpu_now() - cpu2;
    }
    auto assess = [&](const MixtureResult& r, double secs, double cpu, std::uint64_t salt) {
      MethodOutcome mo;
      mo.recipe = r.recipe;
      mo.predicted = r.total;
      mo.seconds = secs;
      mo.cpu_seconds = cpu;
      // The replica: the recipe made with the TRUE pigments, measured like the target (the global
      // one is the replica the local database holds).
      const auto rc = truth.concentration_vector(r.recipe);
      const Measurement rep = salt == 2 ? global_replica : replica(r, salt);
      for (std::size_t b = 0; b < tm.bands.size(); ++b) {
        mo.rho_error_measured += std::abs(rep.bands[b].rho - tm.bands[b].rho) / tm.bands[b].rho;
        const MixedParameters pt = truth.mix(tc, b), pr = truth.mix(rc, b);
        const double rt = model.rho(pt.albedo(), pt.sigma_t_per_mm(), o.thickness_mm);
        const double rr = model.rho(pr.albedo(), pr.sigma_t_per_mm(), o.thickness_mm);
        mo.rho_error_exact += std::abs(rr - rt) / rt;
        mo.mfp_error += std::abs(1.0 / pr.sigma_t_per_mm() - 1.0 / pt.sigma_t_per_mm()) * pt.sigma_t_per_mm();
        const Distance d = measured_distance(bt[b], rep.bands[b]);
        mo.distance.total += d.total, mo.distance.rho += d.rho, mo.distance.shape += d.shape;
      }
      const double nb = static_cast<double>(tm.bands.size());
      mo.rho_error_measured /= nb, mo.rho_error_exact /= nb, mo.mfp_error /= nb;
      return mo;
    };
    to.naive = assess(naive, naive_seconds, naive_cpu, 1);
    to.global = assess(global, global_seconds, global_cpu, 2);
    if (o.local) to.local = assess(local, local_seconds, local_cpu, 3);
    return outcome_json(to).dump();
  };
  for (const std::string& to : executor.run(targets.size(), 1, one_target, &progress))
    out.targets.push_back(outcome_from_json(nlohmann::json::parse(to)));
  progress.finish();
  out.total_seconds = seconds_since(study_t0);
  return out;
}

void write_study_report(const StudyResult& r, const StudyOptions& o, const std::string& folder,
                        const std::string& command) {
  make_directories(folder, "study report folder");
  auto mean = [&](auto get) {
    double s = 0;
    for (const auto& t : r.targets) s += get(t);
    return s / static_cast<double>(r.targets.size());
  };
  std::ostringstream md;
  md << "# Synthetic validation of the fitting and recipe pipeline (spec §3.9.1, Fig. 3.11)\n\n"
     << "Generated by `" << command << "`. Everything below is measured by the Monte Carlo engine "
     << "(`optics::run_mc`, disk source of radius " << o.synth.source_radius_mm << " mm, " << o.synth.photons
     << " photons per band, profile noise " << o.synth.profile_noise * 100 << " %, ρ noise ±"
     << o.synth.rho_noise << "); every fit weights the reflectance term by w_ρ = " << o.rho_weight
     << " (forward.h; 1 is eq. 3.7 as printed, the distances below are the unweighted F)"
     << "; the fitter inverts quantized diffusion + the ρ table, so the test is not an inverse crime. "
        "Pigments: "
     << "spec Table A.3 (" << r.truth.num_bands() << " bands). Database: " << r.database_samples
     << " samples (§3.5.1 layout), thickness " << o.thickness_mm << " mm; " << r.targets.size()
     << " targets. Replicas are made with the true pigments and measured like the targets.\n\n";
  md << "| method | mean rel. ρ error (MC) | mean rel. ρ error (exact) | mean rel. reduced-mfp error | "
        "target–replica distance (mean) | predicted distance (mean) | time per recipe, wall (s) | CPU (s) "
        "|\n|---|---|---|---|---|---|---|---|\n";
  auto row = [&](const char* name, auto pick) {
    md << "| " << name << " | "
       << fmt("%.3f %%", 100 * mean([&](const auto& t) { return pick(t).rho_error_measured; })) << " | "
       << fmt("%.3f %%", 100 * mean([&](const auto& t) { return pick(t).rho_error_exact; })) << " | "
       << fmt("%.2f %%", 100 * mean([&](const auto& t) { return pick(t).mfp_error; })) << " | "
       << fmt("%.5f", mean([&](const auto& t) { return pick(t).distance.total; })) << " | "
       << fmt("%.5f", mean([&](const auto& t) { return pick(t).predicted.total; })) << " | "
       << fmt("%.3f", mean([&](const auto& t) { return pick(t).seconds; })) << " | "
       << fmt("%.3f", mean([&](const auto& t) { return pick(t).cpu_seconds; })) << " |\n";
  };
  row("naive: fit parameters directly (Fig. 3.11)",
      [](const TargetOutcome& t) -> const MethodOutcome& { return t.naive; });
  row("global (§3.5.4)", [](const TargetOutcome& t) -> const MethodOutcome& { return t.global; });
  if (o.local) row("local (§3.6)", [](const TargetOutcome& t) -> const MethodOutcome& { return t.local; });
  const std::uint64_t target_photons = o.target_photons > 0 ? o.target_photons : o.synth.photons;
  md << "\nNoise floor of the ρ error: the targets' own MC ρ̄ against the exact ρ of their true parameters, "
     << fmt("%.3f %%", 100 * mean([](const TargetOutcome& t) { return t.target_rho_noise; }))
     << " (mean over targets and bands; targets and replicas measured with " << target_photons
     << " photons per band, the database with " << o.synth.photons
     << "). A recipe that reproduced each target's ρ̄ exactly would show this exact ρ error.\n";
  if (o.local) {
    int better = 0, worse = 0, kept = 0;
    for (const auto& t : r.targets) {
      better += t.local.distance.total < t.global.distance.total;
      worse += t.local.distance.total > t.global.distance.total;
      kept += t.local_accepted_round == 0;
    }
    md << "\nLocal vs global (target–replica distance): local lower on " << better << " of "
       << r.targets.size() << " targets, higher on " << worse
       << "; the global recipe kept (no local round scored better) on " << kept << ". Local database: the "
       << r.database_samples << " samples"
       << (o.local_adds_global_replica ? " plus each target's global replica (§3.9.2)" : "")
       << "; colour-pigment σs prior λ = " << fmt("%g", o.pigment_fit.scattering_prior) << ".\n";
  }
  md << "\nSpec, for comparison: synthetic targets 0.10 % mean relative reflectance error and 6.44 % mean "
        "relative "
        "reduced-mean-free-path error (§3.9.1); real targets, target–replica distance 0.00644 (global) and "
        "0.00276 (local) (§3.9.2, Tables A.1/A.2).\n\n";
  md << "Pigment estimation for the whole database: " << fmt("%.2f", r.pigment_seconds) << " s wall, "
     << fmt("%.2f", r.pigment_cpu_seconds)
     << " s process CPU (single fits + staged global fit); MC synthesis of database and targets: "
     << fmt("%.1f", r.synth_seconds) << " s; whole study " << fmt("%.0f", r.total_seconds) << " s wall.\n\n";
  md << "## Per target (appearance distance Σ_λ F, target vs replica)\n\n| target | naive | global | local "
        "| local round kept | global ρ error (exact) | target ρ̄ noise |\n|---|---|---|---|---|---|---|\n";
  for (const auto& t : r.targets)
    md << "| " << t.name << " | " << fmt("%.5f", t.naive.distance.total) << " | "
       << fmt("%.5f", t.global.distance.total) << " | "
       << (o.local ? fmt("%.5f", t.local.distance.total) : std::string("–")) << " | "
       << (o.local ? std::to_string(t.local_accepted_round) : std::string("–")) << " | "
       << fmt("%.3f %%", 100 * t.global.rho_error_exact) << " | " << fmt("%.3f %%", 100 * t.target_rho_noise)
       << " |\n";
  md << "\n## Estimated vs true pigment parameters (1/mm)\n\n| pigment | band | σs true | σs est. | σa true "
        "| σa est. |\n"
        "|---|---|---|---|---|---|\n";
  for (std::size_t p = 0; p < r.truth.components.size(); ++p)
    for (std::size_t b = 0; b < r.truth.num_bands(); ++b)
      md << "| " << r.truth.components[p] << " | " << r.truth.band_centres_nm[b] << " nm | "
         << fmt("%.4g", r.truth.sigma_s_per_mm[p][b]) << " | "
         << fmt("%.4g", r.estimated.sigma_s_per_mm[p][b]) << " | "
         << fmt("%.4g", r.truth.sigma_a_per_mm[p][b]) << " | "
         << fmt("%.4g", r.estimated.sigma_a_per_mm[p][b]) << " |\n";
  write_file_atomic((std::filesystem::path(folder) / "fit_validation.md").string(), md.str());

  SvgPlot plot("Target–replica appearance distance (synthetic, MC)", "target", "Σ_λ F");
  plot.set_log_y(true);
  auto series = [&](const char* label, auto pick) {
    PlotSeries s;
    s.label = label;
    s.markers = true;
    for (std::size_t i = 0; i < r.targets.size(); ++i) {
      s.x.push_back(static_cast<double>(i + 1));
      s.y.push_back(pick(r.targets[i]).distance.total);
    }
    plot.add(s);
  };
  series("naive (parameters directly)",
         [](const TargetOutcome& t) -> const MethodOutcome& { return t.naive; });
  series("global", [](const TargetOutcome& t) -> const MethodOutcome& { return t.global; });
  if (o.local) series("local", [](const TargetOutcome& t) -> const MethodOutcome& { return t.local; });
  plot.write((std::filesystem::path(folder) / "fit_validation.svg").string());
}

}  // namespace appfab::fit
