// BandColorimeter — the colour of band values: reconstruction (reconstruction.h) and the XYZ sum
// under an illuminant (colorimetry.h) folded into one 3 × bands affine map, for anything measured
// or predicted per band (a measurement's ρ̄, a recipe's ρ, a profile sample) with no pigments
// involved.
//
// Contract
//   BandColorimeter(reconstructor, illuminant, reflectance_per_value): band values v (one per band of
//   the reconstructor, in the reconstructor's band order) are first scaled by reflectance_per_value
//   (finite, > 0; 1 when v are reflectance factors already; recipe/color.h passes F_t(0)(1 − 2C1(1/η))
//   for the ρ table's inside-to-inside ρ), then reconstructed and integrated:
//     XYZ = W (o + R s v) = xyz_offset + xyz_matrix v      (exactly, to rounding)
//   with W the tristimulus weights of the illuminant on the reconstructor's grid.
//   xyz()/lab()/srgb() take num_bands() values (Error(kInvalidArgument) otherwise); lab() is
//   relative to the illuminant's white (Y = 100), srgb() Bradford-adapts that white to sRGB's.
//   spectrum(v) is the reconstructed reflectance factor on the reconstructor's grid.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "appfab/color/colorimetry.h"
#include "appfab/color/reconstruction.h"
#include "appfab/color/srgb.h"

namespace appfab::color {

class BandColorimeter {
 public:
  BandColorimeter(const Reconstructor& reconstructor, const Spectrum& illuminant,
                  double reflectance_per_value = 1.0);

  std::size_t num_bands() const { return reconstructor_.num_bands(); }
  Xyz xyz(const double* band_values) const;  // num_bands() values, unchecked
  Xyz xyz(const std::vector<double>& band_values) const;
  Lab lab(const std::vector<double>& band_values) const;
  SrgbColour srgb(const std::vector<double>& band_values) const;
  Eigen::VectorXd spectrum(const std::vector<double>& band_values) const;

  const Reconstructor& reconstructor() const { return reconstructor_; }
  const TristimulusWeights& weights() const { return weights_; }
  const Xyz& white() const { return weights_.white; }
  double reflectance_per_value() const { return scale_; }

 private:
  void check(const std::vector<double>& v) const;
  Reconstructor reconstructor_;
  TristimulusWeights weights_;
  double scale_ = 1.0;
  Eigen::Matrix<double, 3, Eigen::Dynamic> xyz_matrix_;
  Eigen::Vector3d xyz_offset_;
};

}  // namespace appfab::color
