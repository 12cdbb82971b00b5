// appfab measure — a session + calibration -> the measurement file the fitter reads (spec §3.4),
// or, with --virtual, the whole virtual instrument (sim firmware, virtual camera, calibration run
// included) for a virtual sample with known optics.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "appfab/calibration/pipeline.h"
#include "appfab/calibration/virtual_instrument.h"
#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/fit/pigments.h"
#include "appfab/recipe/recipe.h"
#include "capture_common.h"
#include "cli.h"
#include "numbers.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

struct MeasureArgs {
  std::string session, calibration, out, sample, work_dir, geometry, fit_range;
  std::string thickness;
  std::string pigments, recipe, sample_model = "qd";
  double eta = 1.41;
  bool is_virtual = false, ignore_patches = false, json = false, no_noise = false;
  std::uint64_t seed = 1;
  double drift = 0.05;
  double sim_speed = calibration::VirtualRunOptions{}.sim_speed;
};

std::optional<std::array<double, 2>> parse_fit_range(const std::string& text) {
  if (text.empty()) return std::nullopt;
  // Exactly two finite numbers: "1,2,3" and "1,2x" are errors, not "1,2".
  const std::vector<double> v = parse_numbers(text, "--fit-range (R0,R1 in mm)", 2);
  if (!(v[0] >= 0 && v[1] > v[0]))
    throw Error(ErrorCode::kInvalidArgument, "--fit-range = '" + text + "': expected 0 <= R0 < R1 (mm)");
  return std::array<double, 2>{v[0], v[1]};
}

// The virtual sample of a recipe mixed from a pigment set: per band the linear mix of eq. 3.13
// (σs = Σ c_p σs_p, σt = Σ c_p σt_p), named after the recipe — a replica "fabricated" virtually.
calibration::VirtualSample mixed_sample(const MeasureArgs& a) {
  const fit::PigmentSet s = fit::read_pigments(a.pigments);
  const recipe::Recipe r = recipe::read_recipe(a.recipe);
  const std::vector<double> c = s.concentration_vector(r.concentrations);
  calibration::VirtualSample v;
  v.name = r.name;
  v.eta = a.eta;
  v.model = a.sample_model;
  for (std::size_t b = 0; b < s.num_bands(); ++b) {
    const fit::MixedParameters mp = s.mix(c, b);
    calibration::VirtualSampleBand vb;
    vb.centre_nm = s.band_centres_nm[b];
    vb.albedo = mp.albedo();
    vb.sigma_t_per_mm = mp.sigma_t_per_mm();
    v.bands.push_back(vb);
  }
  v.validate("the mix of recipe '" + a.recipe + "' under pigments '" + a.pigments + "'");
  return v;
}

nlohmann::json summary(const calibration::MeasureResult& r) {
  nlohmann::json bands = nlohmann::json::array();
  for (std::size_t b = 0; b < r.measurement.bands.size(); ++b) {
    const auto& bm = r.measurement.bands[b];
    nlohmann::json j = {{"centre_nm", bm.centre_nm},        {"rho", bm.rho},
                        {"rho_sigma", bm.rho_sigma},        {"led_drift", r.drift[b]},
                        {"profile_points", bm.r_mm.size()}, {"fit_range_source", r.fit_ranges[b].source}};
    if (bm.fit_range_mm) j["fit_range_mm"] = *bm.fit_range_mm;
    bands.push_back(j);
  }
  return {{"sample", r.measurement.sample}, {"bands", bands}};
}

void print_human(const nlohmann::json& doc, const std::vector<std::string>& written) {
  std::cout << "sample " << doc["sample"].get<std::string>() << "\n";
  for (const auto& b : doc["bands"]) {
    std::printf("  %5.0f nm  rho = %.5f +- %.5f  drift = %.4f  ", b["centre_nm"].get<double>(),
                b["rho"].get<double>(), b["rho_sigma"].get<double>(), b["led_drift"].get<double>());
    if (b.contains("fit_range_mm")) {
      std::printf("fit range %.3f-%.3f mm", b["fit_range_mm"][0].get<double>(),
                  b["fit_range_mm"][1].get<double>());
    } else {
      std::printf("%s", b["fit_range_source"].get<std::string>().c_str());
    }
    if (b.contains("truth")) {
      std::printf("  | rendered rho = %.5f (error %+.3f %%), profile chi2/n = %.2f",
                  b["truth"]["rendered_rho"].get<double>(), b["truth"]["rho_error_percent"].get<double>(),
                  b["truth"]["profile_chi2_per_point"].get<double>());
    }
    std::printf("\n");
  }
  for (const auto& w : written) std::cout << "  wrote " << w << "\n";
  std::cout.flush();
}

// The files `measure --out M.json` writes beside M.json (calibration/pipeline.cpp export_measurement).
std::vector<std::string> measurement_files(const std::string& out) {
  const std::filesystem::path p(out);
  const std::string base = (p.parent_path() / p.stem()).string();
  std::vector<std::string> files = {base + ".exr", base + ".csv"};
  for (int b = 0; b < 16; ++b)
    for (const char* kind : {".reflectance.png", ".profile.png"})
      files.push_back(base + ".b" + std::to_string(b) + kind);
  return files;
}

void run_measure(const MeasureArgs& a) {
  if (a.thickness.empty()) usage_error("measure: --thickness-mm is required");
  calibration::MeasureOptions mo;
  mo.thickness_mm = parse_thickness_mm(a.thickness);
  mo.eta = a.eta;
  mo.use_patches = !a.ignore_patches;
  mo.fit.override_mm = parse_fit_range(a.fit_range);
  OutputFiles created;  // folders this run creates go again should it fail
  const auto parent = std::filesystem::path(a.out).parent_path();
  if (a.is_virtual && a.sample.empty() == (a.pigments.empty() || a.recipe.empty()))
    usage_error("measure: --virtual needs --sample S.json, or --pigments P.json with --recipe R.json");
  if (!a.is_virtual && !(a.pigments.empty() && a.recipe.empty()))
    usage_error("measure: --pigments and --recipe need --virtual");
  if (!a.is_virtual && (a.session.empty() || a.calibration.empty()))
    usage_error("measure needs --session DIR and --calibration cal.json (or --virtual)");
  if (!parent.empty()) created.folder(parent.string(), "--out");
  if (a.is_virtual) {
    const auto sample = a.sample.empty() ? mixed_sample(a) : calibration::read_virtual_sample(a.sample);
    calibration::VirtualRunOptions vo;
    vo.geometry =
        a.geometry.empty() ? camera::default_device_geometry() : camera::load_device_geometry(a.geometry);
    vo.thickness_mm = mo.thickness_mm;
    vo.work_dir = a.work_dir.empty() ? a.out + ".sessions" : a.work_dir;
    vo.seed = a.seed;
    vo.drift_amplitude = a.drift;
    vo.noise = !a.no_noise;
    vo.sim_speed = a.sim_speed;
    vo.measure = mo;
    created.folder(vo.work_dir, a.work_dir.empty() ? "--out (its .sessions folder)" : "--work-dir");
    const auto run = calibration::run_virtual_instrument(sample, vo);
    const auto written = calibration::export_measurement(a.out, run.result);
    created.commit();
    nlohmann::json doc = summary(run.result);
    for (std::size_t b = 0; b < run.rendered_rho.size(); ++b) {
      const auto& bm = run.result.measurement.bands[b];
      double chi2 = 0;
      std::size_t n = 0;
      for (std::size_t i = 0; i < bm.r_mm.size(); ++i) {
        if (bm.profile_sigma[i] > 0) {
          const double z = (bm.profile[i] - run.rendered_profile[b][i]) / bm.profile_sigma[i];
          chi2 += z * z;
          ++n;
        }
      }
      doc["bands"][b]["truth"] = {{"rendered_rho", run.rendered_rho[b]},
                                  {"rho_error_percent", 100 * (bm.rho / run.rendered_rho[b] - 1)},
                                  {"profile_chi2_per_point", n ? chi2 / static_cast<double>(n) : 0.0},
                                  {"drift_calibration_run", run.drift_calibration_run[b]},
                                  {"drift_sample_run", run.drift_sample_run[b]}};
    }
    doc["calibration_id"] = run.calibration.id;
    doc["sessions"] = {run.calibration_session, run.sample_session};
    doc["written"] = written;
    if (a.json) {
      print_json(doc);
    } else {
      print_human(doc, written);
    }
    return;
  }
  const auto cal = calibration::read_calibration(a.calibration);
  const auto session = capture::Session::open(a.session);
  mo.sample = session.manifest()
                  .value("extra", nlohmann::json::object())
                  .value("sample", std::filesystem::path(a.out).stem().string());
  const auto res = calibration::measure_session(session, cal, mo);
  const auto written = calibration::export_measurement(a.out, res);
  created.commit();
  nlohmann::json doc = summary(res);
  doc["written"] = written;
  if (a.json) {
    print_json(doc);
  } else {
    print_human(doc, written);
  }
}

void register_measure(CLI::App& app, Globals&) {
  static MeasureArgs a;
  auto* sub = app.add_subcommand("measure",
                                 "Session + calibration -> measurement (M.json, M.exr, M.csv, previews); "
                                 "--virtual runs the virtual instrument");
  reads_folder(sub->add_option("--session", a.session, "Session folder of the sample run"));
  reads(sub->add_option("--calibration", a.calibration, "Calibration file (appfab calibrate)"));
  sub->add_option("--thickness-mm", a.thickness, "Sample thickness in mm, or inf");
  sub->add_option("--eta", a.eta, "Relative refractive index of the sample")->capture_default_str();
  writes(sub->add_option("--out", a.out, "Measurement file to write (M.json)")->required(),
         measurement_files);
  sub->add_flag("--virtual", a.is_virtual,
                "Run the virtual instrument (sim firmware + virtual camera + calibration run)");
  reads(sub->add_option("--sample", a.sample, "Virtual sample (appfab.virtual_sample JSON) for --virtual"));
  reads(
      sub->add_option("--pigments", a.pigments,
                      "--virtual: pigment set (appfab.pigments) to mix --recipe from, instead of --sample"));
  reads(sub->add_option("--recipe", a.recipe,
                        "--virtual: the recipe (appfab.recipe) mixed into the virtual sample"));
  sub->add_option("--sample-model", a.sample_model, "--virtual with --recipe: render by 'qd' or 'mc'")
      ->capture_default_str()
      ->check(CLI::IsMember({"qd", "mc"}));
  writes(sub->add_option("--work-dir", a.work_dir,
                         "Where --virtual keeps its sessions (default: <out>.sessions)"));
  reads(sub->add_option("--geometry", a.geometry,
                        "Device geometry JSON for --virtual (default data/device/default.json)"));
  sub->add_option("--seed", a.seed, "Seed of the virtual bench (noise, LED drift)");
  sub->add_option("--drift", a.drift, "LED drift amplitude between virtual runs (fraction)")
      ->capture_default_str();
  sub->add_option("--sim-speed", a.sim_speed, "--virtual: sim firmware device time per real time (> 0)")
      ->capture_default_str();
  sub->add_flag("--no-noise", a.no_noise, "Virtual camera without shot/read noise");
  sub->add_flag("--ignore-patches", a.ignore_patches, "Do not correct the LED drift with the four patches");
  sub->add_option("--fit-range", a.fit_range, "Override the fitting range: R0,R1 in mm");
  add_json_flag(sub, a.json);
  sub->callback([] { run_measure(a); });
}

}  // namespace
APPFAB_CLI_COMMAND(52, register_measure);
}  // namespace appfab::cli
