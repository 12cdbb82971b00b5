#include "appfab/calibration/virtual_instrument.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "appfab/camera/records.h"
#include "appfab/camera/virtual_camera.h"
#include "appfab/capture/firmware_capture.h"
#include "appfab/capture/runner.h"
#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"
#include "appfab/optics/mc.h"
#include "appfab/optics/qd.h"
#include "appfab/optics/rho_table.h"

namespace appfab::calibration {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void bad(const std::string& where, const std::string& field, const std::string& why) {
  json_field_error(where, field, why);
}

// A whole number in [lo, hi], checked before the cast (a cast of -5 or 1e30 to uint64 is undefined).
std::uint64_t count(const JsonField& f, double lo, double hi, const std::string& range) {
  const double v = f.number();
  if (!(v >= lo && v <= hi && v == std::floor(v)))
    f.fail(nlohmann::json(v).dump() + ": must be a whole number in " + range);
  return static_cast<std::uint64_t>(v);
}

// A profile table with log-linear interpolation between bin centres, zero beyond the last bin.
struct BinnedProfile {
  std::vector<double> r, v;
  double operator()(double x) const {
    if (x <= r.front()) return v.front();
    if (x >= r.back()) return 0.0;
    const auto it = std::upper_bound(r.begin(), r.end(), x);
    const std::size_t i = static_cast<std::size_t>(it - r.begin());
    const double f = (x - r[i - 1]) / (r[i] - r[i - 1]);
    if (v[i - 1] > 0 && v[i] > 0)
      return std::exp((1 - f) * std::log(v[i - 1]) + f * std::log(v[i]));  // log-linear
    return std::max(0.0, (1 - f) * v[i - 1] + f * v[i]);
  }
};

void remove_virtual_session(const std::string& dir) {
  if (!fs::exists(dir)) return;
  const std::string manifest = dir + "/session.json";
  bool ours = false;
  if (fs::exists(manifest)) {
    try {
      const auto j = read_json_file(manifest);
      ours = j.value("device", nlohmann::json::object()).value("uri", "") == "virtual" ||
             j.value("extra", nlohmann::json::object()).value("virtual_instrument", false);
    } catch (const std::exception&) {
      ours = false;
    }
  }
  if (!ours) {
    throw Error(ErrorCode::kInvalidArgument,
                "'" + dir + "' exists and is not a virtual-bench session; refusing to overwrite it");
  }
  fs::remove_all(dir);
}

}  // namespace

namespace {
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), at);
  const std::size_t i = static_cast<std::size_t>(it - x.begin());
  const double f = (at - x[i - 1]) / (x[i] - x[i - 1]);
  return (1 - f) * y[i - 1] + f * y[i];
}
}  // namespace

double VirtualSampleSpectrum::albedo_at(double l) const { return interpolate(wavelength_nm, albedo, l); }
double VirtualSampleSpectrum::sigma_t_at(double l) const {
  return interpolate(wavelength_nm, sigma_t_per_mm, l);
}
double VirtualSampleSpectrum::rho_at(double l) const {
  return rho.empty() ? -1.0 : interpolate(wavelength_nm, rho, l);
}

void VirtualSample::validate(const std::string& where) const {
  if (!(eta > 1 && eta <= 3)) bad(where, "eta", nlohmann::json(eta).dump() + ": must be in (1, 3]");
  if (model != "qd" && model != "mc") bad(where, "model", "'" + model + "': expected \"qd\" or \"mc\"");
  if (spectral()) {
    if (!bands.empty()) bad(where, "bands", "a sample gives either \"bands\" or \"spectrum\", not both");
    const auto& sp = spectrum;
    const std::size_t n = sp.wavelength_nm.size();
    if (n < 2) bad(where, "spectrum.wavelength_nm", "needs at least 2 wavelengths");
    if (sp.albedo.size() != n || sp.sigma_t_per_mm.size() != n || (!sp.rho.empty() && sp.rho.size() != n))
      bad(where, "spectrum", "every curve needs one value per wavelength (" + std::to_string(n) + ")");
    for (std::size_t i = 0; i < n; ++i) {
      const std::string at = std::string(1, '[').append(std::to_string(i)).append("]");
      if (!(sp.wavelength_nm[i] > 0 && std::isfinite(sp.wavelength_nm[i])))
        bad(where, "spectrum.wavelength_nm" + at, "must be finite and > 0");
      if (i > 0 && !(sp.wavelength_nm[i] > sp.wavelength_nm[i - 1]))
        bad(where, "spectrum.wavelength_nm" + at,
            nlohmann::json(sp.wavelength_nm[i]).dump() + " nm does not follow " +
                nlohmann::json(sp.wavelength_nm[i - 1]).dump() + " nm (wavelengths must increase)");
      if (!(sp.albedo[i] > 0 && sp.albedo[i] < 1))
        bad(where, "spectrum.albedo" + at, nlohmann::json(sp.albedo[i]).dump() + ": must be in (0, 1)");
      if (!(sp.sigma_t_per_mm[i] > 0 && std::isfinite(sp.sigma_t_per_mm[i])))
        bad(where, "spectrum.sigma_t_per_mm" + at, "must be finite and > 0");
      if (!sp.rho.empty() && !(sp.rho[i] >= 0 && sp.rho[i] < 2))
        bad(where, "spectrum.rho" + at, "must be in [0, 2) (inside-to-inside, eq. 3.2)");
    }
  } else if (bands.empty()) {
    bad(where, "bands", "no bands (and no \"spectrum\")");
  }
  if (mc_photons < 1000 || mc_photons > optics::kMaxMcPhotons)
    bad(where, "mc_photons",
        std::to_string(mc_photons) + ": must be in [1000, 1e10] (the Monte Carlo limit)");
  for (std::size_t b = 0; b < bands.size(); ++b) {
    const auto& vb = bands[b];
    const std::string pre = "bands[" + std::to_string(b) + "].";
    if (!(vb.centre_nm > 0)) bad(where, pre + "centre_nm", "must be > 0");
    if (!(vb.albedo > 0 && vb.albedo < 1))
      bad(where, pre + "albedo", nlohmann::json(vb.albedo).dump() + ": must be in (0, 1)");
    if (!(vb.sigma_t_per_mm > 0 && std::isfinite(vb.sigma_t_per_mm)))
      bad(where, pre + "sigma_t_per_mm", "must be > 0");
    if (vb.rho >= 0 && !(vb.rho < 2))
      bad(where, pre + "rho", "must be in [0, 2) (inside-to-inside, eq. 3.2)");
  }
}

VirtualSample virtual_sample_from_json(const nlohmann::json& j, const std::string& where) {
  check_header(j, where, "appfab.virtual_sample", 1);
  const JsonField doc(j, where);
  VirtualSample s;
  s.name = doc.text_or("name", s.name);
  s.eta = doc.number_or("eta", s.eta);
  s.model = doc.text_or("model", s.model);
  if (const auto n = doc.find("mc_photons"))
    s.mc_photons = count(*n, 1000, static_cast<double>(optics::kMaxMcPhotons), "[1000, 1e10]");
  if (const auto n = doc.find("mc_seed")) s.mc_seed = count(*n, 0, 0x1p53, "[0, 2^53]");
  if (const auto found = doc.find("spectrum")) {
    if (doc.has("bands")) doc["bands"].fail("a sample gives either \"bands\" or \"spectrum\", not both");
    const JsonField js = *found;
    js.object();
    s.spectrum.wavelength_nm = js["wavelength_nm"].numbers();
    if (js.has("sigma_a_per_mm") || js.has("sigma_s_per_mm")) {
      if (js.has("albedo") || js.has("sigma_t_per_mm"))
        js.fail("give albedo + sigma_t_per_mm or sigma_a_per_mm + sigma_s_per_mm, not both");
      const auto sa = js["sigma_a_per_mm"].numbers();
      const auto ss = js["sigma_s_per_mm"].numbers(sa.size());
      for (std::size_t i = 0; i < sa.size(); ++i) {
        const std::string at = std::string(1, '[').append(std::to_string(i)).append("]");
        if (!(sa[i] >= 0)) bad(where, "spectrum.sigma_a_per_mm" + at, "must be finite and >= 0");
        if (!(ss[i] > 0)) bad(where, "spectrum.sigma_s_per_mm" + at, "must be finite and > 0");
        s.spectrum.sigma_t_per_mm.push_back(sa[i] + ss[i]);    // reduced σt' = σs' + σa
        s.spectrum.albedo.push_back(ss[i] / (sa[i] + ss[i]));  // α' = σs'/σt'
      }
    } else {
      s.spectrum.albedo = js["albedo"].numbers();
      s.spectrum.sigma_t_per_mm = js["sigma_t_per_mm"].numbers();
    }
    if (js.has("rho")) s.spectrum.rho = js["rho"].numbers();
    s.validate(where);
    return s;
  }
  const JsonField bands = doc["bands"];
  for (std::size_t b = 0; b < bands.size(); ++b) {
    const JsonField jb = bands[b];
    VirtualSampleBand vb;
    vb.centre_nm = jb["centre_nm"].number();
    vb.albedo = jb["albedo"].number();
    vb.sigma_t_per_mm = jb["sigma_t_per_mm"].number();
    vb.rho = jb.number_or("rho", vb.rho);
    s.bands.push_back(vb);
  }
  s.validate(where);
  return s;
}

nlohmann::json to_json(const VirtualSample& s) {
  nlohmann::json bands = nlohmann::json::array();
  for (const auto& b : s.bands) {
    nlohmann::json jb = {
        {"centre_nm", b.centre_nm}, {"albedo", b.albedo}, {"sigma_t_per_mm", b.sigma_t_per_mm}};
    if (b.rho >= 0) jb["rho"] = b.rho;
    bands.push_back(jb);
  }
  nlohmann::json out = {{"format", "appfab.virtual_sample"},
                        {"version", 1},
                        {"name", s.name},
                        {"eta", s.eta},
                        {"model", s.model},
                        {"mc_photons", s.mc_photons},
                        {"mc_seed", s.mc_seed}};
  if (s.spectral()) {
    nlohmann::json sp = {{"wavelength_nm", s.spectrum.wavelength_nm},
                         {"albedo", s.spectrum.albedo},
                         {"sigma_t_per_mm", s.spectrum.sigma_t_per_mm}};
    if (!s.spectrum.rho.empty()) sp["rho"] = s.spectrum.rho;
    out["spectrum"] = sp;
  } else {
    out["bands"] = bands;
  }
  return out;
}

VirtualSample read_virtual_sample(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  return virtual_sample_from_json(j, path);
}

void VirtualRunOptions::validate() const {
  geometry.validate();
  require(thickness_mm > 0, "thickness_mm", thickness_mm, "must be > 0 (inf for semi-infinite)");
  require(!work_dir.empty(), "VirtualRunOptions.work_dir: empty");
  require(drift_amplitude >= 0 && drift_amplitude < 0.5, "drift_amplitude", drift_amplitude,
          "must be in [0, 0.5)");
  require(gray_reflectance > 0 && gray_reflectance <= 1, "gray_reflectance", gray_reflectance,
          "must be in (0, 1]");
  require(white_rate_dn_per_s > 0, "white_rate_dn_per_s", white_rate_dn_per_s, "must be > 0");
  require(sim_speed > 0 && sim_speed <= 1e6, "sim_speed", sim_speed, "must be in (0, 1e6]");
  require(!device_uri.empty(), "VirtualRunOptions.device_uri: empty");
}

camera::VirtualScene make_virtual_scene(const VirtualSample& sample, const camera::DeviceGeometry& g,
                                        double thickness_mm, std::vector<double>* rendered_rho) {
  sample.validate();
  require(thickness_mm > 0, "thickness_mm", thickness_mm, "must be > 0 (inf for semi-infinite)");
  const double ft = fresnel_product(sample.eta, g.illumination_deg);
  camera::VirtualScene scene;
  scene.name = sample.name;
  if (rendered_rho) rendered_rho->clear();

  // One wavelength: the profile table (r, R) and ρ of a homogeneous sample.
  struct Rendered {
    std::vector<double> r, v;
    double rho = 0;
  };
  auto render = [&](double albedo, double sigma_t_per_mm, double rho, std::uint64_t mc_seed) {
    Rendered out;
    if (sample.model == "qd") {
      // ρ from the optics ρ table for the sample's index (eq. 3.2, the convention the fitter uses), at σ_t·d.
      if (rho < 0) rho = optics::RhoTable::for_eta(sample.eta).rho(albedo, sigma_t_per_mm * thickness_mm);
      // The profile under the fibre's uniformly lit disk (as "mc" and the instrument), tabulated every
      // 0.01 mm over the image (log-linear in between: < 1e-5 relative beyond 0.9 mm).
      const double r_max =
          std::hypot(g.width_px, g.height_px) * g.pixel_pitch_mm + g.first_visible_offset_mm + 2;
      for (double x = 0; x <= r_max; x += 0.01) out.r.push_back(x);
      out.v = optics::qd_disk_profile(albedo, sigma_t_per_mm, sample.eta, thickness_mm,
                                      g.fibre_diameter_mm / 2, out.r);
      for (double& x : out.v) x = std::max(0.0, x);
    } else {
      optics::McSlab slab;
      slab.layers.push_back({albedo, sigma_t_per_mm, 0.0, sample.eta, thickness_mm});
      optics::McOptions mo;
      mo.photons = sample.mc_photons;
      mo.seed = mc_seed;
      mo.r_max_mm = g.profile_r_mm(g.profile_x_end_px) + 1;
      // 0.2 mm annuli: few enough that each holds many photons, fine enough for log-linear
      // interpolation (< 1 % at r = 1 mm, < 0.1 % beyond 3 mm for e^{-mu r}/r profiles).
      mo.r_bins = std::max(10, static_cast<int>(mo.r_max_mm / 0.2));
      optics::McSource disk;
      disk.kind = optics::McSource::kDisk;
      disk.disk_radius_mm = g.fibre_diameter_mm / 2;
      const optics::McResult mr = optics::run_mc(slab, disk, mo);
      out.r = mr.r_mm;
      out.v = mr.R_per_mm2;
      if (rho < 0) {
        optics::McSource inside;
        inside.kind = optics::McSource::kInside;
        // ρ = R_esc / (1 − 2C1(1/η)): the normalisation of the ρ table (optics/rho_table.h).
        rho =
            optics::run_mc(slab, inside, mo).diffuse_reflectance / optics::rho_exit_normalization(sample.eta);
      }
    }
    out.rho = rho;
    return out;
  };

  if (!sample.spectral()) {
    for (std::size_t b = 0; b < sample.bands.size(); ++b) {
      const auto& vb = sample.bands[b];
      Rendered one =
          render(vb.albedo, vb.sigma_t_per_mm, vb.rho, sample.mc_seed + static_cast<std::uint64_t>(b));
      scene.profile.push_back(BinnedProfile{std::move(one.r), std::move(one.v)});
      scene.observed_reflectance.push_back(ft * one.rho);  // eq. 3.4
      if (rendered_rho) rendered_rho->push_back(one.rho);
    }
    return scene;
  }

  // A spectral sample: each band is the LED-weighted mean of the monochromatic renderings
  // (a monochrome camera integrates S_b(λ)·X(λ) over λ; camera/led_spectrum.h).
  const auto& sp = sample.spectrum;
  if (g.leds.empty()) {
    throw Error(ErrorCode::kInvalidArgument, "virtual sample '" + sample.name +
                                                 "' is spectral, but device geometry '" + g.name +
                                                 "' has no LED spectra (field 'leds')");
  }
  for (int b = 0; b < g.band_count(); ++b) {
    const camera::LedSpectrum& led = g.leds[static_cast<std::size_t>(b)];
    const auto [lo, hi] = led.support_nm();
    if (lo < sp.wavelength_nm.front() || hi > sp.wavelength_nm.back()) {
      char msg[300];
      std::snprintf(msg, sizeof msg,
                    "virtual sample '%s': its spectrum (%g..%g nm) does not cover band %d's LED (%g..%g nm)",
                    sample.name.c_str(), sp.wavelength_nm.front(), sp.wavelength_nm.back(), b, lo, hi);
      throw Error(ErrorCode::kInvalidArgument, msg);
    }
    const camera::BandQuadrature q = camera::band_quadrature(led, sp.wavelength_nm);
    Rendered sum;
    for (std::size_t j = 0; j < q.nodes_nm.size(); ++j) {
      const double l = q.nodes_nm[j], w = q.weights[j];
      const Rendered one = render(sp.albedo_at(l), sp.sigma_t_at(l), sp.rho_at(l),
                                  sample.mc_seed + 1000 * static_cast<std::uint64_t>(b) + j);
      if (j == 0) {
        sum.r = one.r;
        sum.v.assign(one.v.size(), 0.0);
      }
      for (std::size_t i = 0; i < one.v.size(); ++i) sum.v[i] += w * one.v[i];
      sum.rho += w * one.rho;
    }
    scene.profile.push_back(BinnedProfile{std::move(sum.r), std::move(sum.v)});
    scene.observed_reflectance.push_back(ft * sum.rho);  // eq. 3.4, band-weighted
    if (rendered_rho) rendered_rho->push_back(sum.rho);
  }
  return scene;
}

VirtualRunResult run_virtual_instrument(const VirtualSample& sample, const VirtualRunOptions& o) {
  sample.validate();
  o.validate();
  const auto& g = o.geometry;
  const int nb = g.band_count();
  if (!sample.spectral() && static_cast<int>(sample.bands.size()) != nb) {
    throw Error(ErrorCode::kInvalidArgument, "virtual sample '" + sample.name + "' has " +
                                                 std::to_string(sample.bands.size()) + " bands, the device " +
                                                 std::to_string(nb));
  }
  for (int b = 0; b < nb && !sample.spectral(); ++b) {
    if (std::abs(sample.bands[b].centre_nm - g.band_centres_nm[b]) > 0.5) {
      throw Error(ErrorCode::kInvalidArgument, "virtual sample band " + std::to_string(b) + " is at " +
                                                   std::to_string(sample.bands[b].centre_nm) +
                                                   " nm, the device's at " +
                                                   std::to_string(g.band_centres_nm[b]) + " nm");
    }
  }
  VirtualRunResult out;
  const camera::VirtualScene scene = make_virtual_scene(sample, g, o.thickness_mm, &out.rendered_rho);

  auto one_run = [&](const std::string& kind, const std::string& dir, const camera::VirtualScene& run_scene,
                     const capture::CapturePlan& plan, std::uint32_t program_id, std::uint64_t seed,
                     std::vector<double>& drift, std::function<void(camera::VirtualBenchCamera&)> keep) {
    remove_virtual_session(dir);
    camera::VirtualCameraOptions co;
    co.white_rate_dn_per_s = std::vector<double>(static_cast<std::size_t>(nb), o.white_rate_dn_per_s);
    drift = camera::random_led_drift(nb, o.drift_amplitude, seed);
    co.led_drift = drift;
    co.noise = o.noise;
    co.seed = seed;
    // The sim firmware runs the plan as an appfab.program; the camera renders each exposure with the
    // LED state the firmware reports for it (capture/firmware_capture.h).
    camera::LedState lit;
    camera::VirtualBenchCamera cam(g, run_scene, co, [&lit](std::int64_t) { return lit; });
    capture::ProgramTiming timing;
    timing.id = program_id;
    const fw::Program program = capture::program_from_plan(plan, timing);
    device::DeviceOptions dopt;
    dopt.transport.sim_speed = o.sim_speed;
    device::Device dev = device::Device::open(o.device_uri, dopt);
    capture::SessionInfo info;
    info.kind = kind;
    info.plan = capture::plan_from_program(program, "virtual instrument, " + kind + " run");
    info.geometry = g;
    info.device = capture::describe_firmware_device(dev, o.device_uri, co.serial);
    const auto ci = cam.info();
    info.camera = {
        {"name", ci.name}, {"driver", ci.driver}, {"serial", ci.serial}, {"bit_depth", ci.bit_depth}};
    info.extra = {{"virtual_scene", run_scene.name}, {"led_drift", drift}, {"virtual_instrument", true}};
    capture::Session s = capture::Session::create(dir, info);
    capture::run_firmware_capture(s, cam, dev, program, [&lit](const camera::LedState& l) { lit = l; });
    if (keep) keep(cam);
  };

  // 1. The one-time gray-target calibration run (eq. 3.5): reflectance steps and darks only.
  camera::VirtualScene gray;
  gray.name = "gray target";
  gray.gray_target = true;
  gray.observed_reflectance = std::vector<double>(static_cast<std::size_t>(nb), o.gray_reflectance);
  capture::CapturePlan cal_plan =
      capture::standard_plan(nb, o.reflectance_exposures_us, o.profile_exposures_us);
  std::erase_if(cal_plan.steps,
                [](const capture::CaptureStep& s) { return s.name.rfind("profile_", 0) == 0; });
  cal_plan.steps.back().exposures_us = o.reflectance_exposures_us;
  cal_plan.name = "gray target";
  out.calibration_session = o.work_dir + "/calibration";
  one_run("calibration", out.calibration_session, gray, cal_plan, 1, o.seed * 2 + 1,
          out.drift_calibration_run, nullptr);
  out.calibration = calibrate_session(capture::Session::open(out.calibration_session),
                                      std::vector<double>(static_cast<std::size_t>(nb), o.gray_reflectance));

  // 2. The sample run.
  const capture::CapturePlan plan =
      capture::standard_plan(nb, o.reflectance_exposures_us, o.profile_exposures_us);
  out.sample_session = o.work_dir + "/sample";
  std::vector<std::vector<double>> truth_table;
  std::function<double(int, double)> truth;
  std::shared_ptr<camera::VirtualBenchCamera> kept;
  one_run("sample", out.sample_session, scene, plan, 2, o.seed * 2 + 2, out.drift_sample_run,
          [&](camera::VirtualBenchCamera& cam) {
            // Keep what was rendered along every scan line.
            truth_table.assign(static_cast<std::size_t>(nb), {});
            for (int b = 0; b < nb; ++b) {
              for (int x = g.profile_x_start_px; x < g.profile_x_end_px; ++x) {
                truth_table[b].push_back(cam.rendered_profile(b, g.profile_r_mm(x)));
              }
            }
          });
  MeasureOptions mo = o.measure;
  mo.sample = sample.name;
  mo.thickness_mm = o.thickness_mm;
  mo.eta = sample.eta;
  out.result = measure_session(capture::Session::open(out.sample_session), out.calibration, mo);
  out.rendered_profile = truth_table;
  out.result.measurement.provenance["synthetic"] = {{"virtual_sample", to_json(sample)},
                                                    {"rendered_rho", out.rendered_rho},
                                                    {"thickness_mm", o.thickness_mm},
                                                    {"drift_calibration_run", out.drift_calibration_run},
                                                    {"drift_sample_run", out.drift_sample_run}};
  return out;
}

}  // namespace appfab::calibration
