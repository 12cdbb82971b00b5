#include "appfab/calibration/calibration.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numbers>

#include "appfab/camera/records.h"
#include "appfab/core/bands.h"
#include "appfab/core/error.h"
#include "appfab/core/version.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"
#include "appfab/optics/fresnel.h"

namespace appfab::calibration {
namespace {

[[noreturn]] void bad(const std::string& where, const std::string& field, const std::string& why) {
  json_field_error(where, field, why);
}

std::string now_utc() { return camera::utc_now_iso8601(); }
std::string fnv1a(const std::string& s) { return camera::fnv1a_hex(s); }

}  // namespace

RegionMean region_mean(const capture::HdrImage& hdr, const camera::Roi& roi, const std::string& region) {
  capture::require_valid(hdr, roi, region);
  RegionMean m;
  double sum = 0, var = 0;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      sum += hdr.rate_dn_per_s.at(x, y);
      const double s = hdr.sigma_dn_per_s.at(x, y);
      var += s * s;
    }
  }
  m.pixels = static_cast<std::size_t>(roi.width) * roi.height;
  m.mean = sum / static_cast<double>(m.pixels);
  m.sigma = std::sqrt(var) / static_cast<double>(m.pixels);
  return m;
}

void Calibration::validate(const std::string& where) const {
  if (bands.empty()) bad(where, "bands", "no bands");
  for (std::size_t b = 0; b < bands.size(); ++b) {
    const auto& c = bands[b];
    const std::string pre = "bands[" + std::to_string(b) + "].";
    if (!(c.centre_nm > 0)) bad(where, pre + "centre_nm", "must be > 0");
    if (!(c.target_reflectance > 0 && c.target_reflectance <= 1))
      bad(where, pre + "target_reflectance", "must be in (0, 1]");
    if (!(c.gray_rate_dn_per_s > 0 && std::isfinite(c.gray_rate_dn_per_s))) {
      bad(where, pre + "gray_rate_dn_per_s", "must be finite and > 0");
    }
    if (!(c.gray_rate_sigma >= 0 && std::isfinite(c.gray_rate_sigma)))
      bad(where, pre + "gray_rate_sigma", "must be >= 0");
    for (int i = 0; i < 4; ++i) {
      if (!(c.patch_rate_dn_per_s[i] > 0 && std::isfinite(c.patch_rate_dn_per_s[i]))) {
        bad(where, pre + "patch_rate_dn_per_s[" + std::to_string(i) + "]", "must be finite and > 0");
      }
    }
  }
  if (geometry_hash.size() != 16) bad(where, "device.geometry_hash", "must be 16 hex digits");
}

void Calibration::check_device(const std::string& serial, const camera::DeviceGeometry& geometry) const {
  if (serial != device_serial) {
    throw Error(ErrorCode::kInvalidArgument, "calibration " + id + " was made on device '" + device_serial +
                                                 "', not on this device '" + serial + "'");
  }
  if (geometry.hash() != geometry_hash) {
    throw Error(ErrorCode::kInvalidArgument, "calibration " + id + " was made with device geometry " +
                                                 geometry_hash + ", this run uses '" + geometry.name + "' (" +
                                                 geometry.hash() + ")");
  }
  std::vector<double> centres;
  for (const auto& b : bands) centres.push_back(b.centre_nm);
  check_band_centres(centres, "calibration " + id, geometry.band_centres_nm,
                     "device geometry '" + geometry.name + "'");
}

nlohmann::json to_json(const Calibration& c) {
  nlohmann::json bands = nlohmann::json::array();
  for (const auto& b : c.bands) {
    bands.push_back({{"centre_nm", b.centre_nm},
                     {"target_reflectance", b.target_reflectance},
                     {"gray_rate_dn_per_s", b.gray_rate_dn_per_s},
                     {"gray_rate_sigma", b.gray_rate_sigma},
                     {"patch_rate_dn_per_s", b.patch_rate_dn_per_s}});
  }
  return {{"format", "appfab.calibration"},
          {"version", 1},
          {"id", c.id},
          {"created_utc", c.created_utc},
          {"device", {{"serial", c.device_serial}, {"geometry_hash", c.geometry_hash}}},
          {"target", c.target_name},
          {"session", c.session},
          {"bands", bands},
          {"provenance", c.provenance}};
}

std::string Calibration::compute_id() const {
  Calibration copy = *this;
  copy.id.clear();
  return fnv1a(to_json(copy).dump());
}

Calibration calibration_from_json(const nlohmann::json& j, const std::string& where) {
  check_header(j, where, "appfab.calibration", 1);
  const JsonField doc(j, where);
  Calibration c;
  c.id = doc["id"].text();
  c.created_utc = doc["created_utc"].text();
  const JsonField device = doc["device"];
  c.device_serial = device["serial"].text();
  c.geometry_hash = device["geometry_hash"].text();
  c.target_name = doc["target"].text();
  c.session = doc["session"].text();
  const JsonField bands = doc["bands"];
  for (std::size_t b = 0; b < bands.size(); ++b) {
    const JsonField jb = bands[b];
    CalibrationBand cb;
    cb.centre_nm = jb["centre_nm"].number();
    cb.target_reflectance = jb["target_reflectance"].number();
    cb.gray_rate_dn_per_s = jb["gray_rate_dn_per_s"].number();
    cb.gray_rate_sigma = jb["gray_rate_sigma"].number();
    const auto rates = jb["patch_rate_dn_per_s"].numbers(4);
    for (int i = 0; i < 4; ++i) cb.patch_rate_dn_per_s[i] = rates[i];
    c.bands.push_back(cb);
  }
  if (j.contains("provenance")) c.provenance = j["provenance"];
  c.validate(where);
  if (c.compute_id() != c.id) bad(where, "id", "does not match the content (file edited or corrupted)");
  return c;
}

Calibration read_calibration(const std::string& path) {
  return calibration_from_json(read_json_file(path), path);
}

void write_calibration(const std::string& path, const Calibration& c) {
  c.validate(path);
  write_file_atomic(path, to_json(c).dump(2) + "\n");
}

Calibration calibrate_gray_target(const std::vector<capture::HdrImage>& hdr, const camera::DeviceGeometry& g,
                                  const std::vector<double>& target_reflectance,
                                  const std::string& device_serial) {
  require(static_cast<int>(hdr.size()) == g.band_count(),
          "calibrate_gray_target: " + std::to_string(hdr.size()) + " HDR images for " +
              std::to_string(g.band_count()) + " bands");
  require(target_reflectance.size() == hdr.size(),
          "calibrate_gray_target: one target reflectance per band needed");
  Calibration c;
  c.created_utc = now_utc();
  c.device_serial = device_serial;
  c.geometry_hash = g.hash();
  c.target_name = "gray target";
  for (int b = 0; b < g.band_count(); ++b) {
    const std::string band =
        "gray target band " + std::to_string(b) + " (" + std::to_string(g.band_centres_nm[b]) + " nm)";
    require(hdr[b].width() == g.width_px && hdr[b].height() == g.height_px,
            band + ": HDR image size differs from the device geometry");
    CalibrationBand cb;
    cb.centre_nm = g.band_centres_nm[b];
    cb.target_reflectance = target_reflectance[b];
    require(cb.target_reflectance > 0 && cb.target_reflectance <= 1, "target_reflectance",
            cb.target_reflectance, "must be in (0, 1]");
    const RegionMean l = region_mean(hdr[b], g.reflectance_roi, band + " reflectance ROI");
    if (!(l.mean > 0))
      throw Error(ErrorCode::kNumerical, band + ": gray target radiance is not > 0 (LED off?)");
    cb.gray_rate_dn_per_s = l.mean;
    cb.gray_rate_sigma = l.sigma;
    for (int i = 0; i < 4; ++i) {
      const RegionMean p = region_mean(hdr[b], g.patches[i].roi, band + " patch " + g.patches[i].name);
      if (!(p.mean > 0))
        throw Error(ErrorCode::kNumerical, band + " patch " + g.patches[i].name + ": radiance is not > 0");
      cb.patch_rate_dn_per_s[i] = p.mean;
    }
    c.bands.push_back(cb);
  }
  c.provenance = {{"software", std::string("appfab ") + version() + " (git " + git_revision() + ")"}};
  c.id = c.compute_id();
  return c;
}

double drift_ratio(const std::array<double, 4>& run, const std::array<double, 4>& cal) {
  double s = 0;
  for (int i = 0; i < 4; ++i) {
    if (!(run[i] > 0 && std::isfinite(run[i]))) {
      throw Error(ErrorCode::kNumerical, "reflectance-standard patch " + std::to_string(i) +
                                             ": run radiance " + std::to_string(run[i]) + " DN/s is not > 0");
    }
    if (!(cal[i] > 0 && std::isfinite(cal[i]))) {
      throw Error(ErrorCode::kNumerical,
                  "reflectance-standard patch " + std::to_string(i) + ": calibration radiance is not > 0");
    }
    s += run[i] / cal[i];
  }
  return s / 4;  // §3.4: the average radiance ratio of the four patches
}

double fresnel_product(double eta, double illumination_deg) {
  require(eta > 1 && eta <= 3, "eta", eta, "must be in (1, 3]");
  require(illumination_deg >= 0 && illumination_deg < 90, "illumination_deg", illumination_deg,
          "must be in [0, 90)");
  // F_t(0°) for the light leaving towards the camera (by reciprocity the same as entering at 0°),
  // F_t(45°) for the LED light entering the sample (eq. 3.4).
  const double ft0 = optics::fresnel_transmittance(1.0, eta, 1.0);
  const double ft45 =
      optics::fresnel_transmittance(1.0, eta, std::cos(illumination_deg * std::numbers::pi / 180));
  return ft0 * ft45;
}

double rho_bar(double sample_rate, double gray_rate, double target_reflectance, double drift,
               double ft_product) {
  require(gray_rate > 0, "gray_rate_dn_per_s", gray_rate, "must be > 0");
  require(drift > 0, "drift", drift, "must be > 0");
  require(ft_product > 0 && ft_product <= 1, "ft_product", ft_product, "must be in (0, 1]");
  require(std::isfinite(sample_rate), "sample_rate_dn_per_s", sample_rate, "must be finite");
  return target_reflectance / ft_product * sample_rate / (drift * gray_rate);  // eq. 3.6
}

Profile extract_profile(const capture::HdrImage& hdr, const camera::DeviceGeometry& g, int band,
                        double scale) {
  require(scale > 0 && std::isfinite(scale), "profile scale", scale, "must be finite and > 0");
  require(hdr.width() == g.width_px && hdr.height() == g.height_px,
          "extract_profile: HDR image size differs from the device geometry");
  const camera::Fibre& f = g.fibre_for_band(band);
  const camera::Roi line{g.profile_x_start_px, f.row_px, g.profile_x_end_px - g.profile_x_start_px, 1};
  capture::require_valid(hdr, line, "profile scan line of band " + std::to_string(band));
  Profile p;
  for (int x = g.profile_x_start_px; x < g.profile_x_end_px; ++x) {
    p.r_mm.push_back(g.profile_r_mm(x));
    p.value.push_back(hdr.rate_dn_per_s.at(x, f.row_px) / scale);
    p.sigma.push_back(hdr.sigma_dn_per_s.at(x, f.row_px) / scale);
  }
  return p;
}

void FitRangeOptions::validate() const {
  rule.validate();
  if (override_mm) {
    require((*override_mm)[0] >= 0 && (*override_mm)[0] < (*override_mm)[1], "FitRangeOptions.override_mm[0]",
            (*override_mm)[0], "must be >= 0 and < override_mm[1]");
  }
}

FitRange find_fit_range(const Profile& p, const FitRangeOptions& o) {
  o.validate();
  if (o.override_mm) {
    FitRange out;
    out.found = true;
    out.range_mm = *o.override_mm;
    out.source = "override";
    return out;
  }
  return optics::find_fit_range(p.r_mm, p.value, p.sigma, o.rule);
}

}  // namespace appfab::calibration
