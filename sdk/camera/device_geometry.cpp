#include "appfab/camera/device_geometry.h"

#include "appfab/camera/records.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/input_limits.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"

namespace appfab::camera {
namespace {

[[noreturn]] void bad(const std::string& where, const std::string& field, const std::string& why) {
  json_field_error(where, field, why);
}

Roi roi_from(const JsonField& j) {
  return Roi{j["x"].int32(), j["y"].int32(), j["width"].int32(), j["height"].int32()};
}

nlohmann::json roi_json(const Roi& r) {
  return {{"x", r.x}, {"y", r.y}, {"width", r.width}, {"height", r.height}};
}

void check_roi(const DeviceGeometry& g, const Roi& r, const std::string& where, const std::string& name) {
  if (r.width <= 0 || r.height <= 0 || r.x < 0 || r.y < 0 || r.x + r.width > g.width_px ||
      r.y + r.height > g.height_px) {
    bad(where, name,
        "ROI (" + std::to_string(r.x) + ", " + std::to_string(r.y) + ", " + std::to_string(r.width) + " x " +
            std::to_string(r.height) + ") is empty or outside the " + std::to_string(g.width_px) + "x" +
            std::to_string(g.height_px) + " sensor");
  }
}

}  // namespace

const Fibre& DeviceGeometry::fibre_for_band(int band) const {
  for (const auto& f : fibres) {
    if (f.band == band) return f;
  }
  throw Error(ErrorCode::kNotFound,
              "device geometry '" + name + "': no profile fibre for band " + std::to_string(band));
}

double DeviceGeometry::profile_r_mm(int x_px) const {
  return (x_px + 0.5 - profile_x_start_px) * pixel_pitch_mm + first_visible_offset_mm;
}

double DeviceGeometry::fibre_centre_x_mm() const {
  return profile_x_start_px * pixel_pitch_mm - first_visible_offset_mm;
}

void DeviceGeometry::validate(const std::string& where) const { validate(where, ""); }

void DeviceGeometry::validate(const std::string& where, const std::string& prefix) const {
  if (width_px <= 0 || height_px <= 0) bad(where, prefix + "sensor.width_px/height_px", "must be > 0");
  // Every frame of the run is a sensor-sized image: the image limits of io/input_limits.h hold.
  try {
    check_image_size("sensor", width_px, height_px);
  } catch (const Error& e) {
    bad(where, prefix + "sensor.width_px/height_px", e.what());
  }
  if (bit_depth < 8 || bit_depth > 16)
    bad(where, prefix + "sensor.bit_depth", std::to_string(bit_depth) + ": must be 8..16");
  if (!(pixel_pitch_mm > 0)) bad(where, prefix + "sensor.pixel_pitch_mm", "must be > 0");
  if (!(electrons_per_dn > 0)) bad(where, prefix + "sensor.electrons_per_dn", "must be > 0");
  if (!(read_noise_dn >= 0)) bad(where, prefix + "sensor.read_noise_dn", "must be >= 0");
  if (!(black_level_dn >= 0)) bad(where, prefix + "sensor.black_level_dn", "must be >= 0");
  if (band_centres_nm.empty()) bad(where, prefix + "bands_nm", "no bands");
  for (double b : band_centres_nm) {
    if (!(b > 0)) bad(where, prefix + "bands_nm", "wavelengths must be > 0");
  }
  if (!(illumination_deg > 0 && illumination_deg < 90))
    bad(where, prefix + "reflectance.illumination_deg", "must be in (0, 90)");
  check_roi(*this, reflectance_roi, where, prefix + "reflectance.roi");
  for (std::size_t i = 0; i < patches.size(); ++i) {
    check_roi(*this, patches[i].roi, where, prefix + "patches[" + std::to_string(i) + "].roi");
    if (!(patches[i].reflectance > 0 && patches[i].reflectance <= 1)) {
      bad(where, prefix + "patches[" + std::to_string(i) + "].reflectance", "must be in (0, 1]");
    }
  }
  if (!(first_visible_offset_mm >= 0)) bad(where, prefix + "profile.first_visible_offset_mm", "must be >= 0");
  if (!(fibre_diameter_mm > 0)) bad(where, prefix + "profile.fibre_diameter_mm", "must be > 0");
  if (profile_x_start_px < 0 || profile_x_end_px > width_px || profile_x_end_px - profile_x_start_px < 8) {
    bad(where, prefix + "profile.x_start_px/x_end_px",
        "scan line must lie on the sensor and span >= 8 pixels");
  }
  if (static_cast<int>(fibres.size()) != band_count()) {
    bad(where, prefix + "profile.fibres",
        std::to_string(fibres.size()) + " fibres for " + std::to_string(band_count()) + " bands");
  }
  if (static_cast<int>(power_ratio_mm2.size()) != band_count()) {
    bad(where, prefix + "profile.power_ratio_mm2", "needs one value per band");
  }
  for (double p : power_ratio_mm2) {
    if (!(p > 0 && std::isfinite(p)))
      bad(where, prefix + "profile.power_ratio_mm2", "values must be finite and > 0");
  }
  for (std::size_t i = 0; i < fibres.size(); ++i) {
    if (fibres[i].row_px < 0 || fibres[i].row_px >= height_px)
      bad(where, prefix + "profile.fibres[" + std::to_string(i) + "].row_px",
          std::to_string(fibres[i].row_px) + ": outside the sensor (rows 0.." +
              std::to_string(height_px - 1) + ")");
  }
  for (int b = 0; b < band_count(); ++b) {
    int n = 0;
    for (const auto& f : fibres) n += f.band == b;
    if (n != 1)
      bad(where, prefix + "profile.fibres", "band " + std::to_string(b) + " needs exactly one fibre");
  }
  if (!leds.empty() && static_cast<int>(leds.size()) != band_count()) {
    bad(where, prefix + "leds",
        std::to_string(leds.size()) + " LED spectra for " + std::to_string(band_count()) + " bands");
  }
  for (std::size_t b = 0; b < leds.size(); ++b) {
    const std::string pre = prefix + "leds[" + std::to_string(b) + "].";
    leds[b].validate(where, pre);
    const double c = leds[b].centroid_nm();
    if (!(std::abs(c - band_centres_nm[b]) <= kMaxLedCentroidOffsetNm)) {
      char msg[200];
      std::snprintf(msg, sizeof msg,
                    "the LED's centroid %.1f nm is %.1f nm from band %zu's centre %g nm (limit %g nm)", c,
                    std::abs(c - band_centres_nm[b]), b, band_centres_nm[b], kMaxLedCentroidOffsetNm);
      bad(where, prefix + "leds[" + std::to_string(b) + "]", msg);
    }
  }
}

BandResponse band_response(const DeviceGeometry& g, const std::vector<double>& grid) {
  if (g.leds.empty())
    throw Error(ErrorCode::kInvalidArgument,
                "device geometry '" + g.name + "' has no LED spectra (field 'leds'): no band response");
  if (grid.size() < 2)
    throw Error(ErrorCode::kInvalidArgument, "band response: needs at least 2 wavelengths");
  for (std::size_t j = 0; j < grid.size(); ++j) {
    if (!std::isfinite(grid[j]) || (j > 0 && !(grid[j] > grid[j - 1])))
      throw Error(ErrorCode::kInvalidArgument, "band response: wavelengths_nm[" + std::to_string(j) +
                                                   "] = " + nlohmann::json(grid[j]).dump() +
                                                   " is not finite or does not increase");
  }
  BandResponse h;
  h.wavelengths_nm = grid;
  for (int b = 0; b < g.band_count(); ++b) {
    const LedSpectrum& led = g.leds[static_cast<std::size_t>(b)];
    const auto [lo, hi] = led.support_nm();
    // Power inside the grid's range, on the LED's own fine quadrature.
    const BandQuadrature q = band_quadrature(led);
    double inside = 0;
    for (std::size_t i = 0; i < q.nodes_nm.size(); ++i)
      if (q.nodes_nm[i] >= grid.front() && q.nodes_nm[i] <= grid.back()) inside += q.weights[i];
    char who_buf[64];
    std::snprintf(who_buf, sizeof who_buf, "band %d (%g nm)", b,
                  g.band_centres_nm[static_cast<std::size_t>(b)]);
    const std::string who = who_buf;
    if (inside < 0.999) {
      char msg[240];
      std::snprintf(msg, sizeof msg,
                    "band response: %.2f %% of %s's LED power lies outside the grid %g..%g nm",
                    100 * (1 - inside), who.c_str(), grid.front(), grid.back());
      throw Error(ErrorCode::kInvalidArgument, msg);
    }
    std::vector<double> w(grid.size(), 0.0);
    double sum = 0;
    for (std::size_t j = 0; j + 1 < grid.size(); ++j) {
      const bool overlaps = grid[j + 1] > lo && grid[j] < hi;
      if (overlaps && grid[j + 1] - grid[j] > led.fwhm_estimate_nm() / 2) {
        char msg[240];
        std::snprintf(msg, sizeof msg,
                      "band response: the grid step %g nm at %g nm is coarser than half the FWHM "
                      "(%g nm) of %s's LED",
                      grid[j + 1] - grid[j], grid[j], led.fwhm_estimate_nm(), who.c_str());
        throw Error(ErrorCode::kInvalidArgument, msg);
      }
      const double half = (grid[j + 1] - grid[j]) / 2;
      w[j] += half * led.relative_power_at(grid[j]);
      w[j + 1] += half * led.relative_power_at(grid[j + 1]);
    }
    for (double v : w) sum += v;
    for (double& v : w) v /= sum;
    h.weights.push_back(std::move(w));
  }
  return h;
}

namespace {
nlohmann::json layout_json(const DeviceGeometry& g) {
  nlohmann::json patches = nlohmann::json::array();
  for (const auto& p : g.patches)
    patches.push_back({{"name", p.name}, {"roi", roi_json(p.roi)}, {"reflectance", p.reflectance}});
  nlohmann::json fibres = nlohmann::json::array();
  for (const auto& f : g.fibres) fibres.push_back({{"band", f.band}, {"row_px", f.row_px}});
  return {{"format", "appfab.device_geometry"},
          {"version", 1},
          {"name", g.name},
          {"sensor",
           {{"width_px", g.width_px},
            {"height_px", g.height_px},
            {"bit_depth", g.bit_depth},
            {"pixel_pitch_mm", g.pixel_pitch_mm},
            {"electrons_per_dn", g.electrons_per_dn},
            {"read_noise_dn", g.read_noise_dn},
            {"black_level_dn", g.black_level_dn}}},
          {"bands_nm", g.band_centres_nm},
          {"reflectance", {{"illumination_deg", g.illumination_deg}, {"roi", roi_json(g.reflectance_roi)}}},
          {"patches", patches},
          {"profile",
           {{"first_visible_offset_mm", g.first_visible_offset_mm},
            {"fibre_diameter_mm", g.fibre_diameter_mm},
            {"x_start_px", g.profile_x_start_px},
            {"x_end_px", g.profile_x_end_px},
            {"fibres", fibres},
            {"power_ratio_mm2", g.power_ratio_mm2}}}};
}
}  // namespace

nlohmann::json to_json(const DeviceGeometry& g) {
  nlohmann::json j = layout_json(g);
  if (!g.leds.empty()) {
    nlohmann::json leds = nlohmann::json::array();
    for (std::size_t b = 0; b < g.leds.size(); ++b) {
      nlohmann::json l = {{"band", b}};
      l.update(to_json(g.leds[b]));
      leds.push_back(l);
    }
    j["leds"] = leds;
  }
  return j;
}

DeviceGeometry device_geometry_from_json(const nlohmann::json& j, const std::string& where) {
  return device_geometry_from_json(JsonField(j, where));
}

DeviceGeometry device_geometry_from_json(const JsonField& doc) {
  check_header(doc, "appfab.device_geometry", 1);
  DeviceGeometry g;
  g.name = doc["name"].text();
  const JsonField s = doc["sensor"];
  g.width_px = s["width_px"].int32();
  g.height_px = s["height_px"].int32();
  g.bit_depth = s["bit_depth"].int32();
  g.pixel_pitch_mm = s["pixel_pitch_mm"].number();
  g.electrons_per_dn = s["electrons_per_dn"].number();
  g.read_noise_dn = s["read_noise_dn"].number();
  g.black_level_dn = s.number_or("black_level_dn", g.black_level_dn);
  g.band_centres_nm = doc["bands_nm"].numbers();
  const JsonField r = doc["reflectance"];
  g.illumination_deg = r["illumination_deg"].number();
  g.reflectance_roi = roi_from(r["roi"]);
  const JsonField p = doc["patches"];
  if (p.size() != 4) p.fail("needs exactly 4 reflectance-standard patches");
  for (std::size_t i = 0; i < 4; ++i) {
    g.patches[i].name = p[i]["name"].text();
    g.patches[i].roi = roi_from(p[i]["roi"]);
    g.patches[i].reflectance = p[i]["reflectance"].number();
  }
  const JsonField pr = doc["profile"];
  g.first_visible_offset_mm = pr["first_visible_offset_mm"].number();
  g.fibre_diameter_mm = pr["fibre_diameter_mm"].number();
  g.profile_x_start_px = pr["x_start_px"].int32();
  g.profile_x_end_px = pr["x_end_px"].int32();
  const JsonField fibres = pr["fibres"];
  for (std::size_t i = 0; i < fibres.size(); ++i)
    g.fibres.push_back(Fibre{fibres[i]["band"].int32(), fibres[i]["row_px"].int32()});
  g.power_ratio_mm2 = pr["power_ratio_mm2"].numbers();
  const std::string prefix = doc.path().empty() ? "" : doc.path() + ".";
  if (const auto found = doc.find("leds")) {  // optional: files before LED spectra have none
    const JsonField leds = *found;
    for (std::size_t b = 0; b < leds.size(); ++b) {
      const JsonField l = leds[b];
      l.object();
      if (l.has("band") && l["band"].int32() != static_cast<int>(b))
        l["band"].fail(std::to_string(l["band"].int32()) + ": the LEDs are listed in band order (expected " +
                       std::to_string(b) + ")");
      g.leds.push_back(led_spectrum_from_json(l));
    }
  }
  g.validate(doc.file(), prefix);
  return g;
}

DeviceGeometry load_device_geometry(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  return device_geometry_from_json(j, path);
}

DeviceGeometry default_device_geometry() { return load_device_geometry(data_path("device/default.json")); }

// Over the layout only (the JSON of files without LED spectra, unchanged): see the header.
std::string DeviceGeometry::hash() const { return fnv1a_hex(layout_json(*this).dump()); }

}  // namespace appfab::camera
