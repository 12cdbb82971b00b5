// The colour of a recipe, P_Lab(c, d) of spec §3.7.1: mix the pigments' Σ linearly by the
// concentrations (eq. 3.13), take ρ per band from the ρ table (eq. 3.2, fit::ForwardModel::rho), turn
// the band reflectances into a spectral reflectance (color::Reconstructor) and that into CIE XYZ and
// CIELAB under a chosen illuminant (and sRGB for display).
//
// Contract
//   RecipeColorModel holds a copy of the pigment set, the forward model (its ρ table must outlive
//   the model; the tables of RhoTable::for_eta do), the reconstructor and the tristimulus weights of
//   the illuminant on the reconstructor's grid. The reconstructor's band centres must match the
//   pigment set's (core/bands.h, 0.5 nm), else Error(kInvalidArgument) naming both.
//   Because reconstruction and the XYZ sum are both linear, XYZ = W (o + R s ρ) is precomputed as a
//   3 × bands matrix and an offset (color::BandColorimeter): lab() costs the ρ lookups and a
//   3 × bands product.
//   c is the full concentration vector in components order, base included (fit::PigmentSet::
//   concentration_vector builds it from a recipe's fractions); thickness_mm > 0 or +inf.
//   Errors from PigmentSet::mix and the ρ table (concentrations, albedo range) pass through.
//   ρ is the ρ table's inside-to-inside reflectance (optics/rho_table.h: 1.085 for a white
//   semi-infinite slab at η = 1.41), not what a viewer in air sees. The colour uses the diffuse
//   reflectance seen from air for light at normal incidence, specular reflection excluded:
//     R = F_t(0) · R_esc = F_t(0) · (1 − 2C1(1/η)) · ρ        (reflectance_per_rho(); 0.895 at η = 1.41)
//   — light that enters through the smooth surface (F_t(0) = 1 − F_r(0)) and escapes (R_esc), the
//   quantity the reflectance factors of the training spectra describe (≤ 1 by energy conservation).
//   rho() and lab_from_rho() speak ρ; spectrum() returns R(λ).
//   with_defaults(pigments, model, illuminant): Gaussian bands (color::kDefaultBandFwhmNm) at the
//   pigments' band centres and color::default_reconstructor (Munsell-trained), illuminant by name
//   (color::illuminant: "D65", "A", "planck:4700", ...).
#pragma once

#include <string_view>
#include <vector>

#include "appfab/color/band_colorimeter.h"
#include "appfab/color/colorimetry.h"
#include "appfab/color/reconstruction.h"
#include "appfab/color/srgb.h"
#include "appfab/fit/forward.h"
#include "appfab/fit/pigments.h"
#include "appfab/recipe/recipe.h"

namespace appfab::recipe {

class RecipeColorModel {
 public:
  RecipeColorModel(const fit::PigmentSet& pigments, const fit::ForwardModel& model,
                   const color::Reconstructor& reconstructor, const color::Spectrum& illuminant);
  static RecipeColorModel with_defaults(const fit::PigmentSet& pigments, const fit::ForwardModel& model,
                                        std::string_view illuminant = "D65");

  // ρ of each band of the mix c at thickness d (eq. 3.13, 3.2).
  std::vector<double> rho(const std::vector<double>& c, double thickness_mm) const;
  // XYZ / Lab of band reflectances (num_bands values) under the model's illuminant.
  color::Xyz xyz_from_rho(const double* rho) const;
  color::Lab lab_from_rho(const std::vector<double>& rho) const;
  // P_Lab(c, d), §3.7.1.
  color::Lab lab(const std::vector<double>& c, double thickness_mm) const;
  color::Lab lab(const Recipe& r) const;  // its concentrations and thickness_mm
  color::SrgbColour srgb(const std::vector<double>& c, double thickness_mm) const;
  // The reconstructed reflectance on reconstructor().wavelengths_nm().
  Eigen::VectorXd spectrum(const std::vector<double>& c, double thickness_mm) const;

  const fit::PigmentSet& pigments() const { return pigments_; }
  const color::Reconstructor& reconstructor() const { return colorimeter_.reconstructor(); }
  const color::TristimulusWeights& weights() const { return colorimeter_.weights(); }
  const color::Xyz& white() const { return colorimeter_.white(); }
  // The colour of any ρ vector (a measurement's ρ̄ too), with the scale below.
  const color::BandColorimeter& colorimeter() const { return colorimeter_; }
  std::size_t num_bands() const { return pigments_.num_bands(); }
  // R / ρ = F_t(0) (1 − 2C1(1/η)) for the model's η (above).
  double reflectance_per_rho() const { return colorimeter_.reflectance_per_value(); }
  static double reflectance_per_rho(double eta);

 private:
  fit::PigmentSet pigments_;
  fit::ForwardModel model_;
  color::BandColorimeter colorimeter_;  // reconstruction and XYZ folded into 3 × bands
};

}  // namespace appfab::recipe
