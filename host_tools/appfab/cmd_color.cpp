// appfab color measurement M.json | color recipe R.json --pigments P.json | color delta --lab .. --lab ..
// The colour of a measurement or of a recipe under an illuminant (spec §3.7.1): the band ρ, as the
// reflectance seen from air (F_t(0)(1 − 2C1(1/η)) ρ, recipe/color.h), become a spectrum
// (color::Reconstructor), the spectrum CIE XYZ, CIELAB and sRGB
// (gamut clipping reported, not hidden); with --out, a swatch PNG and a spectrum plot (SVG).
// The bands' responses come from the device file's LED spectra (--geometry) or, without one,
// Gaussians of color::kDefaultBandFwhmNm at the band centres.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "appfab/camera/device_geometry.h"
#include "appfab/color/band_colorimeter.h"
#include "appfab/color/band_responses.h"
#include "appfab/color/cie.h"
#include "appfab/color/colorimetry.h"
#include "appfab/color/difference.h"
#include "appfab/color/reflectance_sets.h"
#include "appfab/color/srgb.h"
#include "appfab/core/bands.h"
#include "appfab/core/error.h"
#include "appfab/fit/forward.h"
#include "appfab/fit/pigments.h"
#include "appfab/io/measurement.h"
#include "appfab/io/plot.h"
#include "appfab/io/png.h"
#include "appfab/recipe/color.h"
#include "appfab/recipe/recipe.h"
#include "cli.h"
#include "numbers.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

constexpr int kSwatchPx = 128, kSwatchBorderPx = 8;

struct Responses {
  color::BandResponses h;
  std::string source;  // what they come from, for the report
};

// H on the reconstruction grid: from the geometry's LED spectra, or Gaussians at the centres.
Responses band_responses_for(const std::vector<double>& centres_nm, const std::string& geometry_path) {
  const std::vector<double>& grid = color::reflectance_grid_nm();
  if (geometry_path.empty()) {
    char src[96];
    std::snprintf(src, sizeof src, "Gaussian bands, %g nm FWHM (no --geometry)", color::kDefaultBandFwhmNm);
    return {color::gaussian_band_responses(centres_nm, color::kDefaultBandFwhmNm, grid), src};
  }
  const camera::DeviceGeometry g = camera::load_device_geometry(geometry_path);
  if (g.leds.empty()) {
    throw Error(ErrorCode::kInvalidArgument,
                "--geometry = '" + geometry_path + "': the device file has no LED spectra (field 'leds')");
  }
  check_band_centres(g.band_centres_nm, "--geometry '" + geometry_path + "'", centres_nm,
                     "the bands to colour");
  const camera::BandResponse r = camera::band_response(g, grid);
  Responses out;
  out.h.band_centres_nm = g.band_centres_nm;
  out.h.wavelengths_nm = grid;
  out.h.H.resize(static_cast<Eigen::Index>(r.weights.size()), static_cast<Eigen::Index>(grid.size()));
  for (std::size_t b = 0; b < r.weights.size(); ++b)
    for (std::size_t j = 0; j < grid.size(); ++j)
      out.h.H(static_cast<Eigen::Index>(b), static_cast<Eigen::Index>(j)) = r.weights[b][j];
  out.h.validate();
  out.source = "LED spectra of device '" + g.name + "' (" + geometry_path + ")";
  return out;
}

struct ColourResult {
  std::string name, illuminant, responses;
  std::vector<double> centres_nm, rho;
  double reflectance_per_rho = 1;                   // F_t(0)(1 − 2C1(1/η))
  std::vector<double> band_reflectance;             // rho · reflectance_per_rho, seen from air
  std::vector<double> wavelengths_nm, reflectance;  // reconstructed
  double condition_number = 0;
  std::string method;
  color::Xyz xyz, white;
  color::Lab lab;
  color::SrgbColour srgb;
};

std::string hex(const color::SrgbColour& c) {
  char s[8];
  std::snprintf(s, sizeof s, "#%02x%02x%02x", c.rgb8[0], c.rgb8[1], c.rgb8[2]);
  return s;
}

nlohmann::json to_json(const ColourResult& r, const std::vector<std::string>& files) {
  nlohmann::json bands = nlohmann::json::array();
  for (std::size_t b = 0; b < r.rho.size(); ++b)
    bands.push_back({{"centre_nm", r.centres_nm[b]}, {"rho", r.rho[b]}});
  return {{"name", r.name},
          {"illuminant", r.illuminant},
          {"bands", bands},
          {"reflectance_per_rho", r.reflectance_per_rho},
          {"xyz", {{"X", r.xyz.X}, {"Y", r.xyz.Y}, {"Z", r.xyz.Z}}},
          {"white", {{"X", r.white.X}, {"Y", r.white.Y}, {"Z", r.white.Z}}},
          {"lab", {{"L", r.lab.L}, {"a", r.lab.a}, {"b", r.lab.b}}},
          {"srgb",
           {{"hex", hex(r.srgb)},
            {"rgb8", r.srgb.rgb8},
            {"encoded", {r.srgb.encoded.r, r.srgb.encoded.g, r.srgb.encoded.b}},
            {"linear", {r.srgb.linear.r, r.srgb.linear.g, r.srgb.linear.b}},
            {"clipped", r.srgb.clipped},
            {"excess", r.srgb.excess}}},
          {"reconstruction",
           {{"method", r.method},
            {"condition_number", r.condition_number},
            {"band_responses", r.responses},
            {"wavelength_nm", r.wavelengths_nm},
            {"reflectance", r.reflectance}}},
          {"files", files}};
}

// The swatch: the sRGB colour; an out-of-gamut colour gets a black-and-white checkered border so
// the clipping shows in the picture too.
void write_swatch(const std::string& path, const color::SrgbColour& c) {
  ImageF img(kSwatchPx, kSwatchPx, 3);
  for (int y = 0; y < kSwatchPx; ++y) {
    for (int x = 0; x < kSwatchPx; ++x) {
      const bool border = x < kSwatchBorderPx || y < kSwatchBorderPx || x >= kSwatchPx - kSwatchBorderPx ||
                          y >= kSwatchPx - kSwatchBorderPx;
      const float checker = ((x / 4 + y / 4) % 2) ? 1.0f : 0.0f;
      const float rgb[3] = {static_cast<float>(c.encoded.r), static_cast<float>(c.encoded.g),
                            static_cast<float>(c.encoded.b)};
      for (int k = 0; k < 3; ++k) img.at(x, y, k) = (border && c.clipped) ? checker : rgb[k];
    }
  }
  write_png(path, img);
}

void write_spectrum_plot(const std::string& path, const ColourResult& r) {
  SvgPlot plot(
      "Reflectance of " + r.name + " (reconstructed from " + std::to_string(r.rho.size()) + " bands)",
      "wavelength (nm)", "reflectance");
  plot.add({"reconstructed (" + r.method + ")", r.wavelengths_nm, r.reflectance, {}, "", false});
  plot.add({"band values (seen from air)", r.centres_nm, r.band_reflectance, {}, "", true});
  plot.write(path);
}

// The report on stdout / as JSON, and the files in --out.
void report(const ColourResult& r, const std::string& out_dir, bool as_json) {
  std::vector<std::string> files;
  OutputFiles written;
  if (!out_dir.empty()) {
    written.folder(out_dir, "--out");
    const std::string swatch = out_dir + "/swatch.png", plot = out_dir + "/spectrum.svg";
    write_swatch(written.file(swatch), r.srgb);
    write_spectrum_plot(written.file(plot), r);
    files = {swatch, plot};
  }
  written.commit();
  if (as_json) {
    print_json(to_json(r, files));
    return;
  }
  std::printf("%s under %s (%zu bands; %s)\n", r.name.c_str(), r.illuminant.c_str(), r.rho.size(),
              r.responses.c_str());
  std::printf("  XYZ   %.3f %.3f %.3f\n", r.xyz.X, r.xyz.Y, r.xyz.Z);
  std::printf("  Lab   L* %.2f  a* %.2f  b* %.2f\n", r.lab.L, r.lab.a, r.lab.b);
  if (r.srgb.clipped) {
    std::printf("  sRGB  %s (%d, %d, %d)  out of gamut: clipped (a linear channel %.4f outside [0, 1])\n",
                hex(r.srgb).c_str(), r.srgb.rgb8[0], r.srgb.rgb8[1], r.srgb.rgb8[2], r.srgb.excess);
  } else {
    std::printf("  sRGB  %s (%d, %d, %d)  in gamut\n", hex(r.srgb).c_str(), r.srgb.rgb8[0], r.srgb.rgb8[1],
                r.srgb.rgb8[2]);
  }
  std::printf("  reconstruction: %s, cond(H B) = %.1f\n", r.method.c_str(), r.condition_number);
  for (const auto& f : files) std::printf("  wrote %s\n", f.c_str());
}

// ρ per band (the inside-to-inside ρ of eq. 3.2 / 3.6) to colour: the reflectance seen from air,
// F_t(0)(1 − 2C1(1/η)) ρ (recipe::RecipeColorModel::reflectance_per_rho), reconstructed and
// integrated under the illuminant (color::BandColorimeter).
ColourResult colour_of(const std::string& name, const std::vector<double>& centres_nm,
                       const std::vector<double>& rho, double eta, const std::string& illuminant_name,
                       const std::string& geometry_path) {
  const color::Spectrum illuminant = color::illuminant(illuminant_name);  // Error naming an unknown one
  const Responses resp = band_responses_for(centres_nm, geometry_path);
  const color::BandColorimeter cm(color::default_reconstructor(resp.h), illuminant,
                                  recipe::RecipeColorModel::reflectance_per_rho(eta));
  ColourResult r;
  r.name = name;
  r.illuminant = illuminant_name;
  r.responses = resp.source;
  r.centres_nm = centres_nm;
  r.rho = rho;
  r.reflectance_per_rho = cm.reflectance_per_value();
  for (double v : rho) r.band_reflectance.push_back(v * r.reflectance_per_rho);
  r.method = std::string(color::method_name(cm.reconstructor().options().method));
  r.condition_number = cm.reconstructor().condition_number();
  r.wavelengths_nm = cm.reconstructor().wavelengths_nm();
  const Eigen::VectorXd sp = cm.spectrum(rho);
  r.reflectance.assign(sp.data(), sp.data() + sp.size());
  r.xyz = cm.xyz(rho);
  r.white = cm.white();
  r.lab = cm.lab(rho);
  r.srgb = cm.srgb(rho);
  return r;
}

// "L,a,b": three finite numbers; anything else is a usage error (exit 2).
std::string check_lab(const std::string& text) {
  try {
    parse_numbers(text, "--lab", 3);
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

void register_color(CLI::App& app, Globals&) {
  auto* color_cmd = app.add_subcommand("color", "Colour (CIELAB, sRGB) of a measurement or a recipe; ΔE");
  color_cmd->require_subcommand(1);
  static std::string illuminant = "D65", geometry, out;
  static bool as_json = false;
  auto common = [](CLI::App* sub) {
    sub->add_option("--illuminant", illuminant, "Illuminant: " + color::illuminant_names())
        ->capture_default_str();
    reads(sub->add_option(
        "--geometry", geometry,
        "Device geometry whose LED spectra give the band responses (default: Gaussian bands)"));
    writes_folder(sub->add_option("--out", out, "Folder for swatch.png and spectrum.svg"));
    add_json_flag(sub, as_json);
  };

  auto* m = color_cmd->add_subcommand("measurement", "Colour of a measurement's band reflectances ρ̄");
  static std::string measurement_path;
  reads(m->add_option("measurement", measurement_path, "Measurement (appfab.measurement)")->required());
  common(m);
  m->callback([] {
    const Measurement meas = read_measurement(measurement_path);
    std::vector<double> rho;
    for (const auto& b : meas.bands) rho.push_back(b.rho);
    report(colour_of(meas.sample, meas.band_centres_nm(), rho, meas.eta, illuminant, geometry), out, as_json);
  });

  auto* r = color_cmd->add_subcommand("recipe", "Colour of a recipe, P_Lab(c, d) of spec §3.7.1");
  static std::string recipe_path, pigments_path;
  static double eta = 0;
  reads(r->add_option("recipe", recipe_path, "Recipe (appfab.recipe)")->required());
  reads(r->add_option("--pigments", pigments_path, "Pigment set (appfab.pigments)")->required());
  r->add_option("--eta", eta, "Relative index of the cured sample (default: the recipe's, else 1.41)");
  common(r);
  r->callback([] {
    const recipe::Recipe rc = recipe::read_recipe(recipe_path);
    const fit::PigmentSet pigments = fit::read_pigments(pigments_path);
    double n = eta;
    if (n == 0) {
      const auto it = rc.prediction.find("eta");
      n = it != rc.prediction.end() && it->is_number() ? it->get<double>() : 1.41;
    }
    require(std::isfinite(n) && n > 1 && n <= 3, "eta", n, "must be in (1, 3]");
    const fit::ForwardModel model = fit::ForwardModel::at_eta(n);
    // ρ per band of the mix (eq. 3.13, 3.2), then the same colour path as a measurement.
    const color::Spectrum ill = color::illuminant(illuminant);
    const Responses resp = band_responses_for(pigments.band_centres_nm, geometry);
    const recipe::RecipeColorModel cm(pigments, model, color::default_reconstructor(resp.h), ill);
    const std::vector<double> rho = cm.rho(pigments.concentration_vector(rc.concentrations), rc.thickness_mm);
    report(colour_of(rc.name.empty() ? recipe_path : rc.name, pigments.band_centres_nm, rho, n, illuminant,
                     geometry),
           out, as_json);
  });

  auto* d =
      color_cmd->add_subcommand("delta", "Colour differences ΔE00 (CIEDE2000) and ΔE*ab of two Lab colours");
  static std::vector<std::string> labs;
  static bool d_json = false;
  d->add_option("--lab", labs, "L,a,b (give it twice)")
      ->required()
      ->check(CLI::Validator(check_lab, "L,a,b"));
  add_json_flag(d, d_json);
  d->callback([] {
    if (labs.size() != 2)
      usage_error("--lab: give exactly two colours (--lab L,a,b --lab L,a,b), got " +
                  std::to_string(labs.size()));
    const auto a = parse_numbers(labs[0], "--lab", 3), b = parse_numbers(labs[1], "--lab", 3);
    const color::Lab l1{a[0], a[1], a[2]}, l2{b[0], b[1], b[2]};
    const double de00 = color::ciede2000(l1, l2), deab = color::delta_e_ab(l1, l2);
    if (d_json) {
      print_json({{"lab1", a}, {"lab2", b}, {"delta_e00", de00}, {"delta_e_ab", deab}});
      return;
    }
    std::printf("ΔE00 = %.4f  ΔE*ab = %.4f\n", de00, deab);
  });
}

}  // namespace
APPFAB_CLI_COMMAND(75, register_color);
}  // namespace appfab::cli
