// The colour space of F̃ (spec §3.7.1, §3.10) on the colour library.
#include "appfab/perceptual/colour_space.h"

#include <algorithm>
#include <memory>

#include "appfab/color/band_colorimeter.h"
#include "appfab/color/band_responses.h"
#include "appfab/color/cie.h"
#include "appfab/color/colorimetry.h"
#include "appfab/color/difference.h"
#include "appfab/color/reconstruction.h"
#include "appfab/color/reflectance_sets.h"
#include "appfab/color/srgb.h"
#include "appfab/core/bands.h"
#include "appfab/core/error.h"
#include "appfab/recipe/color.h"

namespace appfab::perceptual {

namespace {
// The colour library's illuminant, its errors prefixed with the name as given ("temperature_k = -5:
// must be > 0" alone would not say which option held it).
color::Spectrum named_illuminant(const std::string& name) {
  try {
    return color::illuminant(name);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.find("'" + name + "'") != std::string::npos) throw;
    throw Error(e.code(), "illuminant '" + name + "': " + what);
  }
}
}  // namespace

void check_illuminant(const std::string& name) { (void)named_illuminant(name); }

ColourSpace colour_space(const std::string& illuminant, const std::vector<double>& band_centres_nm,
                         double eta) {
  const color::Spectrum spd = named_illuminant(illuminant);
  // Band values are the ρ table's inside-to-inside reflectances; their colour is that of the diffuse
  // reflectance seen from air, F_t(0) (1 − 2C1(1/η)) ρ, as for the colour of a recipe (recipe/color.h).
  // Reconstruction and the XYZ sum are both linear: one 3 × bands affine map (color::BandColorimeter).
  const auto meter = std::make_shared<const color::BandColorimeter>(
      color::default_reconstructor(color::gaussian_band_responses(band_centres_nm)), spd,
      recipe::RecipeColorModel::reflectance_per_rho(eta));
  ColourSpace c;
  c.illuminant = illuminant;
  c.to_lab = [meter](const std::vector<double>& v) {
    const color::Lab lab = meter->lab(v);
    return Lab{lab.L, lab.a, lab.b};
  };
  c.delta_e = [](const Lab& a, const Lab& b) {
    return color::ciede2000(color::Lab{a[0], a[1], a[2]}, color::Lab{b[0], b[1], b[2]});
  };
  c.to_srgb = [meter](const std::vector<double>& v) {
    const color::SrgbColour s = meter->srgb(v);
    return std::array<double, 3>{s.encoded.r, s.encoded.g, s.encoded.b};
  };
  return c;
}

std::vector<std::string> report_illuminants(const std::string& chosen) {
  std::vector<std::string> out{"D65", "A"};
  if (chosen != "D65" && chosen != "A") out.push_back(chosen);
  return out;
}

double rho_delta_e00(const fit::ForwardModel& model, const fit::PigmentSet& pigments,
                     const std::vector<double>& c, const Measurement& target, const ColourSpace& colour) {
  check_band_centres(pigments.band_centres_nm, "the pigment set", target.band_centres_nm(), "the target");
  std::vector<double> predicted, measured;
  for (std::size_t b = 0; b < pigments.num_bands(); ++b) {
    const fit::MixedParameters mp = pigments.mix(c, b);
    predicted.push_back(
        model.rho(std::min(mp.albedo(), 1.0 - 1e-9), mp.sigma_t_per_mm(), target.thickness_mm));
    measured.push_back(target.bands[b].rho);
  }
  return colour.delta_e(colour.to_lab(predicted), colour.to_lab(measured));
}

}  // namespace appfab::perceptual
