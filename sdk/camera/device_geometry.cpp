#include "appfab/camera/device_geometry.h"

#include "appfab/camera/records.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/input_limits.h"
#include "appfab/io/json_file.h"

namespace appfab::camera {
namespace {

[[noreturn]] void bad(const std::string& where, const std::string& field, const std::string& why) {
  format_error(where, field, why);
}

const nlohmann::json& field(const nlohmann::json& j, const char* name, const std::string& where,
                            const std::string& prefix) {
  if (!j.is_object() || !j.contains(name)) bad(where, prefix + name, "missing");
  return j.at(name);
}

double number(const nlohmann::json& j, const char* name, const std::string& where,
              const std::string& prefix) {
  return json_number(j, name, where, prefix);
}

int integer(const nlohmann::json& j, const char* name, const std::string& where, const std::string& prefix) {
  const auto& v = field(j, name, where, prefix);
  if (!v.is_number_integer()) bad(where, prefix + name, "not an integer");
  const auto i = v.get<std::int64_t>();
  if (i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max())
    bad(where, prefix + name, v.dump() + " is out of range");
  return static_cast<int>(i);
}

Roi roi_from(const nlohmann::json& j, const std::string& where, const std::string& prefix) {
  return Roi{integer(j, "x", where, prefix), integer(j, "y", where, prefix),
             integer(j, "width", where, prefix), integer(j, "height", where, prefix)};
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

void DeviceGeometry::validate(const std::string& where) const {
  if (width_px <= 0 || height_px <= 0) bad(where, "sensor.width_px/height_px", "must be > 0");
  // Every frame of the run is a sensor-sized image: the image limits of io/input_limits.h hold.
  try {
    check_image_size("sensor", width_px, height_px);
  } catch (const Error& e) {
    bad(where, "sensor.width_px/height_px", e.what());
  }
  if (bit_depth < 8 || bit_depth > 16)
    bad(where, "sensor.bit_depth", std::to_string(bit_depth) + ": must be 8..16");
  if (!(pixel_pitch_mm > 0)) bad(where, "sensor.pixel_pitch_mm", "must be > 0");
  if (!(electrons_per_dn > 0)) bad(where, "sensor.electrons_per_dn", "must be > 0");
  if (!(read_noise_dn >= 0)) bad(where, "sensor.read_noise_dn", "must be >= 0");
  if (!(black_level_dn >= 0)) bad(where, "sensor.black_level_dn", "must be >= 0");
  if (band_centres_nm.empty()) bad(where, "bands_nm", "no bands");
  for (double b : band_centres_nm) {
    if (!(b > 0)) bad(where, "bands_nm", "wavelengths must be > 0");
  }
  if (!(illumination_deg > 0 && illumination_deg < 90))
    bad(where, "reflectance.illumination_deg", "must be in (0, 90)");
  check_roi(*this, reflectance_roi, where, "reflectance.roi");
  for (std::size_t i = 0; i < patches.size(); ++i) {
    check_roi(*this, patches[i].roi, where, "patches[" + std::to_string(i) + "].roi");
    if (!(patches[i].reflectance > 0 && patches[i].reflectance <= 1)) {
      bad(where, "patches[" + std::to_string(i) + "].reflectance", "must be in (0, 1]");
    }
  }
  if (!(first_visible_offset_mm >= 0)) bad(where, "profile.first_visible_offset_mm", "must be >= 0");
  if (!(fibre_diameter_mm > 0)) bad(where, "profile.fibre_diameter_mm", "must be > 0");
  if (profile_x_start_px < 0 || profile_x_end_px > width_px || profile_x_end_px - profile_x_start_px < 8) {
    bad(where, "profile.x_start_px/x_end_px", "scan line must lie on the sensor and span >= 8 pixels");
  }
  if (static_cast<int>(fibres.size()) != band_count()) {
    bad(where, "profile.fibres",
        std::to_string(fibres.size()) + " fibres for " + std::to_string(band_count()) + " bands");
  }
  if (static_cast<int>(power_ratio_mm2.size()) != band_count()) {
    bad(where, "profile.power_ratio_mm2", "needs one value per band");
  }
  for (double p : power_ratio_mm2) {
    if (!(p > 0 && std::isfinite(p))) bad(where, "profile.power_ratio_mm2", "values must be finite and > 0");
  }
  for (int b = 0; b < band_count(); ++b) {
    int n = 0;
    for (const auto& f : fibres) {
      if (f.band == b) {
        ++n;
        if (f.row_px < 0 || f.row_px >= height_px) bad(where, "profile.fibres.row_px", "outside the sensor");
      }
    }
    if (n != 1) bad(where, "profile.fibres", "band " + std::to_string(b) + " needs exactly one fibre");
  }
  if (!leds.empty() && static_cast<int>(leds.size()) != band_count()) {
    bad(where, "leds",
        std::to_string(leds.size()) + " LED spectra for " + std::to_string(band_count()) + " bands");
  }
  for (std::size_t b = 0; b < leds.size(); ++b) {
    const std::string pre = "leds[" + std::to_string(b) + "].";
    leds[b].validate(where, pre);
    const double c = leds[b].centroid_nm();
    if (!(std::abs(c - band_centres_nm[b]) <= kMaxLedCentroidOffsetNm)) {
      char msg[200];
      std::snprintf(msg, sizeof msg,
                    "the LED's centroid %.1f nm is %.1f nm from band %zu's centre %g nm (limit %g nm)", c,
                    std::abs(c - band_centres_nm[b]), b, band_centres_nm[b], kMaxLedCentroidOffsetNm);
      bad(where, "leds[" + std::to_string(b) + "]", msg);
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
  if (!j.is_object()) bad(where, "(root)", "not a JSON object");
  const auto& fmt = field(j, "format", where, "");
  if (!fmt.is_string() || fmt.get<std::string>() != "appfab.device_geometry") {
    bad(where, "format", "expected \"appfab.device_geometry\", got " + fmt.dump());
  }
  const int version = integer(j, "version", where, "");
  if (version < 1 || version > 1)
    bad(where, "version", std::to_string(version) + " is not supported (newest: 1)");
  DeviceGeometry g;
  const auto& name = field(j, "name", where, "");
  if (!name.is_string()) bad(where, "name", "not a string");
  g.name = name.get<std::string>();
  const auto& s = field(j, "sensor", where, "");
  g.width_px = integer(s, "width_px", where, "sensor.");
  g.height_px = integer(s, "height_px", where, "sensor.");
  g.bit_depth = integer(s, "bit_depth", where, "sensor.");
  g.pixel_pitch_mm = number(s, "pixel_pitch_mm", where, "sensor.");
  g.electrons_per_dn = number(s, "electrons_per_dn", where, "sensor.");
  g.read_noise_dn = number(s, "read_noise_dn", where, "sensor.");
  if (s.contains("black_level_dn")) g.black_level_dn = number(s, "black_level_dn", where, "sensor.");
  const auto& bands = field(j, "bands_nm", where, "");
  if (!bands.is_array()) bad(where, "bands_nm", "not an array");
  for (const auto& b : bands) {
    if (!b.is_number()) bad(where, "bands_nm", "not a number");
    g.band_centres_nm.push_back(b.get<double>());
  }
  const auto& r = field(j, "reflectance", where, "");
  g.illumination_deg = number(r, "illumination_deg", where, "reflectance.");
  g.reflectance_roi = roi_from(field(r, "roi", where, "reflectance."), where, "reflectance.roi.");
  const auto& p = field(j, "patches", where, "");
  if (!p.is_array() || p.size() != 4) bad(where, "patches", "needs exactly 4 reflectance-standard patches");
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string pre = "patches[" + std::to_string(i) + "].";
    const auto& pn = field(p[i], "name", where, pre);
    if (!pn.is_string()) bad(where, pre + "name", "not a string");
    g.patches[i].name = pn.get<std::string>();
    g.patches[i].roi = roi_from(field(p[i], "roi", where, pre), where, pre + "roi.");
    g.patches[i].reflectance = number(p[i], "reflectance", where, pre);
  }
  const auto& pr = field(j, "profile", where, "");
  g.first_visible_offset_mm = number(pr, "first_visible_offset_mm", where, "profile.");
  g.fibre_diameter_mm = number(pr, "fibre_diameter_mm", where, "profile.");
  g.profile_x_start_px = integer(pr, "x_start_px", where, "profile.");
  g.profile_x_end_px = integer(pr, "x_end_px", where, "profile.");
  const auto& fibres = field(pr, "fibres", where, "profile.");
  if (!fibres.is_array()) bad(where, "profile.fibres", "not an array");
  for (const auto& f : fibres) {
    g.fibres.push_back(Fibre{integer(f, "band", where, "profile.fibres[]."),
                             integer(f, "row_px", where, "profile.fibres[].")});
  }
  const auto& ratios = field(pr, "power_ratio_mm2", where, "profile.");
  if (!ratios.is_array()) bad(where, "profile.power_ratio_mm2", "not an array");
  for (const auto& v : ratios) {
    if (!v.is_number()) bad(where, "profile.power_ratio_mm2", "not a number");
    g.power_ratio_mm2.push_back(v.get<double>());
  }
  if (j.contains("leds")) {  // optional: files before LED spectra have none
    const auto& leds = j["leds"];
    if (!leds.is_array()) bad(where, "leds", "not an array");
    for (std::size_t b = 0; b < leds.size(); ++b) {
      const std::string pre = "leds[" + std::to_string(b) + "].";
      if (leds[b].is_object() && leds[b].contains("band") &&
          !(leds[b]["band"].is_number_integer() &&
            leds[b]["band"].get<std::int64_t>() == static_cast<std::int64_t>(b)))
        bad(where, pre + "band",
            leds[b]["band"].dump() + ": the LEDs are listed in band order (expected " + std::to_string(b) +
                ")");
      g.leds.push_back(led_spectrum_from_json(leds[b], where, pre));
    }
  }
  g.validate(where);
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
