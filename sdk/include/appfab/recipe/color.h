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
//   Because reconstruction and the XYZ sum are both linear, XYZ = W (o + R ρ) is precomputed as a
//   3 × bands matrix and an offset: lab() costs the ρ lookups and a 3 × bands product.
//   c is the full concentration vector in components order, base included (fit::PigmentSet::
//   concentration_vector builds it from a recipe's fractions); thickness_mm > 0 or +inf.
//   Errors from PigmentSet::mix and the ρ table (concentrations, albedo range) pass through.
//   with_defaults(pigments, model, illuminant): Gaussian bands (color::kDefaultBandFwhmNm) at the
//   pigments' band centres and color::default_reconstructor (Munsell-trained), illuminant by name
//   (color::illuminant: "D65", "A", "planck:4700", ...).
#pragma once

#include <string_view>
#include <vector>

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
  const color::Reconstructor& reconstructor() const { return reconstructor_; }
  const color::TristimulusWeights& weights() const { return weights_; }
  const color::Xyz& white() const { return weights_.white; }
  std::size_t num_bands() const { return pigments_.num_bands(); }

 private:
  fit::PigmentSet pigments_;
  fit::ForwardModel model_;
  color::Reconstructor reconstructor_;
  color::TristimulusWeights weights_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> xyz_matrix_;  // W R
  Eigen::Vector3d xyz_offset_;                           // W o
};

}  // namespace appfab::recipe
