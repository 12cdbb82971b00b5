// The colour space of F̃ (spec §3.7.1, §3.10) on the colour library.
#include "appfab/perceptual/colour_space.h"

#include <Eigen/Dense>
#include <algorithm>

#include "appfab/color/band_responses.h"
#include "appfab/color/cie.h"
#include "appfab/color/colorimetry.h"
#include "appfab/color/difference.h"
#include "appfab/color/reconstruction.h"
#include "appfab/color/reflectance_sets.h"
#include "appfab/color/srgb.h"
#include "appfab/core/bands.h"
#include "appfab/core/error.h"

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

ColourSpace colour_space(const std::string& illuminant, const std::vector<double>& band_centres_nm) {
  const color::Spectrum spd = named_illuminant(illuminant);
  const color::Reconstructor rec =
      color::default_reconstructor(color::gaussian_band_responses(band_centres_nm));
  const color::TristimulusWeights w = color::tristimulus_weights(spd, rec.wavelengths_nm());
  // Reconstruction and the XYZ sum are both linear: XYZ = W (o + R v) = M v + m (§3.7.1).
  Eigen::Matrix<double, 3, Eigen::Dynamic> wm(3, static_cast<Eigen::Index>(w.wx.size()));
  for (std::size_t j = 0; j < w.wx.size(); ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    wm(0, jj) = w.wx[j], wm(1, jj) = w.wy[j], wm(2, jj) = w.wz[j];
  }
  const Eigen::Matrix<double, 3, Eigen::Dynamic> m = wm * rec.matrix();
  const Eigen::Vector3d offset = wm * rec.offset();
  const color::Xyz white = w.white;
  const std::size_t nb = band_centres_nm.size();
  auto xyz = [m, offset, nb](const std::vector<double>& v) {
    if (v.size() != nb)
      throw Error(ErrorCode::kInvalidArgument, "colour space: " + std::to_string(v.size()) +
                                                   " band values for " + std::to_string(nb) + " bands");
    Eigen::Vector3d x = offset;
    for (std::size_t b = 0; b < nb; ++b) x += m.col(static_cast<Eigen::Index>(b)) * v[b];
    return color::Xyz{x[0], x[1], x[2]};
  };
  ColourSpace c;
  c.illuminant = illuminant;
  c.to_lab = [xyz, white](const std::vector<double>& v) {
    const color::Lab lab = color::xyz_to_lab(xyz(v), white);
    return Lab{lab.L, lab.a, lab.b};
  };
  c.delta_e = [](const Lab& a, const Lab& b) {
    return color::ciede2000(color::Lab{a[0], a[1], a[2]}, color::Lab{b[0], b[1], b[2]});
  };
  c.to_srgb = [xyz, white](const std::vector<double>& v) {
    const color::SrgbColour s = color::xyz_to_srgb(xyz(v), white);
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
