#include "appfab/calibration/pipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/core/version.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/exr.h"
#include "appfab/io/plot.h"
#include "appfab/io/png.h"

namespace appfab::calibration {
namespace {

const capture::CaptureStep* find_step(const capture::CapturePlan& plan, const std::string& name) {
  for (const auto& s : plan.steps) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

std::vector<camera::Frame> step_frames(const capture::Session& session, const capture::CaptureStep& step) {
  std::vector<camera::Frame> frames;
  for (std::size_t k = 0; k < step.exposures_us.size(); ++k)
    frames.push_back(session.read_frame(step.name, static_cast<int>(k)));
  return frames;
}

void require_complete(const capture::Session& s) {
  if (!s.complete()) {
    throw Error(
        ErrorCode::kInvalidArgument,
        "session '" + s.dir() + "' is not complete" +
            (s.interrupted() ? " (it was interrupted: resume it with `appfab capture --resume`)" : ""));
  }
}

std::string strip_ext(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path;
  return path.substr(0, dot);
}

// Tone map for previews: log10 of the rate over `decades` below the image's 99.9th percentile.
ImageF tone_map(const capture::HdrImage& h, double decades) {
  std::vector<float> v;
  for (std::size_t p = 0; p < h.rate_dn_per_s.data.size(); ++p) {
    if (h.valid.data[p] && h.rate_dn_per_s.data[p] > 0) v.push_back(h.rate_dn_per_s.data[p]);
  }
  ImageF out(h.width(), h.height(), 1, 0.0f);
  if (v.empty()) return out;
  const std::size_t k = static_cast<std::size_t>(0.999 * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  const double top = std::log10(static_cast<double>(v[k]));
  for (std::size_t p = 0; p < out.data.size(); ++p) {
    const double r = h.rate_dn_per_s.data[p];
    if (!h.valid.data[p]) {
      out.data[p] = 1.0f;  // clipped in every exposure: white
    } else if (r > 0) {
      out.data[p] = static_cast<float>(std::clamp((std::log10(r) - top) / decades + 1.0, 0.0, 1.0));
    }
  }
  return out;
}

std::string band_tag(int b) { return "b" + std::to_string(b); }

}  // namespace

std::vector<BandHdr> assemble_session(const capture::Session& session) {
  require_complete(session);
  const camera::DeviceGeometry g = session.geometry();
  const capture::CapturePlan plan = session.plan();
  const capture::HdrOptions opt = capture::hdr_options_for(g);
  std::vector<camera::Frame> darks;
  if (const auto* d = find_step(plan, "dark")) darks = step_frames(session, *d);
  for (std::size_t i = 0; i < darks.size(); ++i) {
    camera::validate_frame(darks[i], g.width_px, g.height_px,
                           "session '" + session.dir() + "' dark frame " + std::to_string(i));
  }
  std::vector<BandHdr> out;
  for (int b = 0; b < g.band_count(); ++b) {
    const auto* rs = find_step(plan, "reflectance_" + band_tag(b));
    if (!rs)
      throw Error(ErrorCode::kNotFound,
                  "session '" + session.dir() + "': plan has no step reflectance_" + band_tag(b));
    BandHdr bh;
    auto frames = step_frames(session, *rs);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      camera::validate_frame(frames[i], g.width_px, g.height_px,
                             "session '" + session.dir() + "' frame " + rs->name + "-" + std::to_string(i));
    }
    bh.reflectance = capture::assemble_hdr(frames, opt, darks);
    if (const auto* ps = find_step(plan, "profile_" + band_tag(b))) {
      auto pf = step_frames(session, *ps);
      for (std::size_t i = 0; i < pf.size(); ++i) {
        camera::validate_frame(pf[i], g.width_px, g.height_px,
                               "session '" + session.dir() + "' frame " + ps->name + "-" + std::to_string(i));
      }
      bh.profile = capture::assemble_hdr(pf, opt, darks);
    }
    out.push_back(std::move(bh));
  }
  return out;
}

Calibration calibrate_session(const capture::Session& session, const std::vector<double>& target_reflectance,
                              const std::string& target_name) {
  if (session.kind() != "calibration") {
    throw Error(ErrorCode::kInvalidArgument, "session '" + session.dir() + "' is a '" + session.kind() +
                                                 "' run, not a gray-target calibration run");
  }
  const auto g = session.geometry();
  require(static_cast<int>(target_reflectance.size()) == g.band_count(),
          "gray target reflectance: " + std::to_string(target_reflectance.size()) + " values for " +
              std::to_string(g.band_count()) + " bands");
  const auto hdr = assemble_session(session);
  std::vector<capture::HdrImage> refl;
  for (const auto& h : hdr) refl.push_back(h.reflectance);
  const std::string serial =
      session.manifest().value("device", nlohmann::json::object()).value("serial", std::string());
  Calibration c = calibrate_gray_target(refl, g, target_reflectance, serial);
  c.target_name = target_name;
  c.session = session.dir();
  c.provenance["plan_hash"] = session.manifest().value("plan_hash", "");
  c.provenance["device"] = session.manifest().value("device", nlohmann::json::object());
  c.id = c.compute_id();
  return c;
}

void MeasureOptions::validate() const {
  require(thickness_mm > 0, "thickness_mm", thickness_mm, "must be > 0 (inf for semi-infinite)");
  require(eta > 1 && eta <= 3, "eta", eta, "must be in (1, 3]");
  fit.validate();
}

MeasureResult measure_session(const capture::Session& session, const Calibration& cal,
                              const MeasureOptions& o) {
  o.validate();
  if (session.kind() != "sample") {
    throw Error(ErrorCode::kInvalidArgument, "session '" + session.dir() + "' is a '" + session.kind() +
                                                 "' run; measure needs a sample run");
  }
  const auto g = session.geometry();
  const nlohmann::json device = session.manifest().value("device", nlohmann::json::object());
  cal.check_device(device.value("serial", std::string()), g);
  MeasureResult res;
  res.hdr = assemble_session(session);
  const double ft = fresnel_product(o.eta, g.illumination_deg);
  Measurement& m = res.measurement;
  m.sample = o.sample;
  m.thickness_mm = o.thickness_mm;
  m.eta = o.eta;
  m.fibre_diameter_mm = g.fibre_diameter_mm;  // the profile fibre: the fitter models its disk (fit/forward.h)
  nlohmann::json bands_prov = nlohmann::json::array();
  for (int b = 0; b < g.band_count(); ++b) {
    const std::string band =
        "band " + std::to_string(b) + " (" + std::to_string(static_cast<int>(g.band_centres_nm[b])) + " nm)";
    const auto& cb = cal.bands[b];
    const capture::HdrImage& rh = res.hdr[b].reflectance;
    const RegionMean ls = region_mean(rh, g.reflectance_roi, band + " reflectance ROI");
    std::array<double, 4> patches{};
    for (int i = 0; i < 4; ++i)
      patches[i] = region_mean(rh, g.patches[i].roi, band + " patch " + g.patches[i].name).mean;
    const double s = o.use_patches ? drift_ratio(patches, cb.patch_rate_dn_per_s) : 1.0;
    BandMeasurement bm;
    bm.centre_nm = g.band_centres_nm[b];
    bm.rho = rho_bar(ls.mean, cb.gray_rate_dn_per_s, cb.target_reflectance, s, ft);  // eq. 3.6
    // ρ̄ is an inside-to-inside reflectance (optics/rho_table.h): a white slab reaches ≈ 1.085.
    if (!(bm.rho >= 0 && bm.rho < 2)) {
      throw Error(ErrorCode::kNumerical, band + ": ρ̄ = " + std::to_string(bm.rho) +
                                             " is outside [0, 2) (wrong calibration, eta or a light leak?)");
    }
    bm.rho_sigma = bm.rho * std::hypot(ls.sigma / ls.mean, cb.gray_rate_sigma / cb.gray_rate_dn_per_s);
    FitRange fr;
    if (res.hdr[b].profile) {
      // K = L_c/ρ_c: the rate of an ideal white Lambertian reflector under this band's 45° LED.
      const double scale = s * cb.gray_rate_dn_per_s / cb.target_reflectance * g.power_ratio_mm2[b];
      const Profile p = extract_profile(*res.hdr[b].profile, g, b, scale);
      bm.r_mm = p.r_mm;
      bm.profile = p.value;
      bm.profile_sigma = p.sigma;
      fr = find_fit_range(p, o.fit);
      if (fr.found) bm.fit_range_mm = fr.range_mm;
    } else {
      fr.source = "no profile step in the plan";
    }
    bands_prov.push_back({{"centre_nm", bm.centre_nm},
                          {"sample_rate_dn_per_s", ls.mean},
                          {"patch_rate_dn_per_s", patches},
                          {"led_drift", s},
                          {"fresnel_ft0_ft45", ft},
                          {"fit_range_source", fr.source},
                          {"fit_range_slope_per_mm", fr.slope_per_mm}});
    res.drift.push_back(s);
    res.sample_rate.push_back(ls.mean);
    res.fit_ranges.push_back(fr);
    m.bands.push_back(std::move(bm));
  }
  const auto& man = session.manifest();
  m.provenance = {{"session", session.dir()},
                  {"session_created_utc", man.value("created_utc", "")},
                  {"plan_hash", man.value("plan_hash", "")},
                  {"device", device},
                  {"camera", man.value("camera", nlohmann::json::object())},
                  {"geometry_hash", g.hash()},
                  {"calibration_id", cal.id},
                  {"calibration_created_utc", cal.created_utc},
                  {"led_drift_corrected", o.use_patches},
                  {"bands", bands_prov},
                  {"software", std::string("appfab ") + version() + " (git " + git_revision() + ")"}};
  if (man.contains("extra")) m.provenance["capture"] = man["extra"];
  m.validate();
  // EXR attributes: everything needed to reproduce the HDR images.
  const capture::CapturePlan plan = session.plan();
  nlohmann::json steps = to_json(plan)["steps"];
  std::int64_t t_first = std::numeric_limits<std::int64_t>::max(), t_last = 0;
  for (const auto& st : plan.steps) {
    for (std::size_t k = 0; k < st.exposures_us.size(); ++k) {
      const auto& r = session.record(st.name, static_cast<int>(k));
      t_first = std::min(t_first, r.timestamp_ns);
      t_last = std::max(t_last, r.timestamp_ns);
    }
  }
  res.exr_attributes = {
      {"appfab.format", "appfab.measurement_hdr/1"},
      {"appfab.sample", o.sample},
      {"appfab.exposure_brackets_us_and_leds", steps.dump()},
      {"appfab.program_hash", man.value("plan_hash", "")},
      {"appfab.firmware_version", device.value("firmware_version", "")},
      {"appfab.board", device.value("board", "")},
      {"appfab.device_uri", device.value("uri", "")},
      {"appfab.device_serial", device.value("serial", "")},
      {"appfab.calibration_id", cal.id},
      {"appfab.geometry_hash", g.hash()},
      {"appfab.session_created_utc", man.value("created_utc", "")},
      {"appfab.first_frame_timestamp_ns", std::to_string(t_first)},
      {"appfab.last_frame_timestamp_ns", std::to_string(t_last)},
      {"appfab.software", std::string("appfab ") + version() + " (git " + git_revision() + ")"},
      {"appfab.units", "DN per second, dark-subtracted HDR (sum of unclipped / total exposure)"}};
  return res;
}

std::vector<std::string> export_measurement(const std::string& json_path, const MeasureResult& res) {
  std::vector<std::string> written;
  const Measurement& m = res.measurement;
  const std::string base = strip_ext(json_path);
  // EXR first, JSON last: the measurement file appears only once everything it refers to exists.
  ExrImage exr;
  exr.width = res.hdr.at(0).reflectance.width();
  exr.height = res.hdr.at(0).reflectance.height();
  for (std::size_t b = 0; b < res.hdr.size(); ++b) {
    exr.add_channel("reflectance." + band_tag(static_cast<int>(b))).data =
        res.hdr[b].reflectance.rate_dn_per_s.data;
    if (res.hdr[b].profile)
      exr.add_channel("profile." + band_tag(static_cast<int>(b))).data =
          res.hdr[b].profile->rate_dn_per_s.data;
    exr.attributes["appfab.band." + band_tag(static_cast<int>(b)) + ".centre_nm"] = m.bands[b].centre_nm;
    exr.attributes["appfab.band." + band_tag(static_cast<int>(b)) + ".led_drift"] = res.drift[b];
  }
  for (const auto& [k, v] : res.exr_attributes.items()) exr.attributes[k] = v.get<std::string>();
  write_exr(base + ".exr", exr);
  written.push_back(base + ".exr");
  // CSV of the profiles.
  std::ostringstream csv;
  csv.precision(9);
  csv << "band,centre_nm,r_mm,value_per_mm2,sigma_per_mm2,in_fit_range\n";
  for (std::size_t b = 0; b < m.bands.size(); ++b) {
    const auto& bm = m.bands[b];
    for (std::size_t i = 0; i < bm.r_mm.size(); ++i) {
      const bool in =
          bm.fit_range_mm && bm.r_mm[i] >= (*bm.fit_range_mm)[0] && bm.r_mm[i] <= (*bm.fit_range_mm)[1];
      csv << b << ',' << bm.centre_nm << ',' << bm.r_mm[i] << ',' << bm.profile[i] << ','
          << bm.profile_sigma[i] << ',' << (in ? 1 : 0) << '\n';
    }
  }
  write_file_atomic(base + ".csv", csv.str());
  written.push_back(base + ".csv");
  // Previews.
  for (std::size_t b = 0; b < res.hdr.size(); ++b) {
    const std::string tag = base + "." + band_tag(static_cast<int>(b));
    write_png(tag + ".reflectance.png", tone_map(res.hdr[b].reflectance, 2.0));
    written.push_back(tag + ".reflectance.png");
    if (!res.hdr[b].profile) continue;
    write_png(tag + ".profile.png", tone_map(*res.hdr[b].profile, 5.0));
    written.push_back(tag + ".profile.png");
    const auto& bm = m.bands[b];
    char title[160];
    std::snprintf(title, sizeof title, "%s: bulk profile, band %zu (%.0f nm), rho = %.4f", m.sample.c_str(),
                  b, bm.centre_nm, bm.rho);
    SvgPlot plot(title, "r [mm]", "R_d(r) [1/mm^2]");
    plot.set_log_y(true);
    PlotSeries s;
    s.label = "measured";
    s.markers = true;
    for (std::size_t i = 0; i < bm.r_mm.size(); ++i) {
      if (bm.profile[i] > 0) {
        s.x.push_back(bm.r_mm[i]);
        s.y.push_back(bm.profile[i]);
      }
    }
    if (s.x.size() < 2) continue;
    plot.add(std::move(s));
    if (bm.fit_range_mm) plot.shade_x((*bm.fit_range_mm)[0], (*bm.fit_range_mm)[1], "fitting range");
    plot.write(tag + ".profile.svg");
    written.push_back(tag + ".profile.svg");
  }
  write_measurement(json_path, m);
  written.push_back(json_path);
  return written;
}

}  // namespace appfab::calibration
