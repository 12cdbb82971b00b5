#include "appfab/color/band_colorimeter.h"

#include <cmath>

#include "appfab/core/error.h"

namespace appfab::color {

BandColorimeter::BandColorimeter(const Reconstructor& reconstructor, const Spectrum& illuminant,
                                 double reflectance_per_value)
    : reconstructor_(reconstructor), scale_(reflectance_per_value) {
  require(reflectance_per_value > 0 && std::isfinite(reflectance_per_value), "reflectance_per_value",
          reflectance_per_value, "must be finite and > 0");
  weights_ = tristimulus_weights(illuminant, reconstructor_.wavelengths_nm());
  const Eigen::Index n = Eigen::Index(weights_.wx.size());
  Eigen::Matrix<double, 3, Eigen::Dynamic> W(3, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    W(0, j) = weights_.wx[std::size_t(j)];
    W(1, j) = weights_.wy[std::size_t(j)];
    W(2, j) = weights_.wz[std::size_t(j)];
  }
  // XYZ = W r, r = o + R (s v): linear throughout, folded once.
  xyz_matrix_ = scale_ * (W * reconstructor_.matrix());
  xyz_offset_ = W * reconstructor_.offset();
}

void BandColorimeter::check(const std::vector<double>& v) const {
  if (v.size() != num_bands())
    throw Error(ErrorCode::kInvalidArgument, "band values: " + std::to_string(v.size()) + " given, " +
                                                 std::to_string(num_bands()) + " bands");
}

Xyz BandColorimeter::xyz(const double* v) const {
  const Eigen::Map<const Eigen::VectorXd> m(v, xyz_matrix_.cols());
  const Eigen::Vector3d x = xyz_offset_ + xyz_matrix_ * m;
  return {x(0), x(1), x(2)};
}

Xyz BandColorimeter::xyz(const std::vector<double>& v) const {
  check(v);
  return xyz(v.data());
}

Lab BandColorimeter::lab(const std::vector<double>& v) const { return xyz_to_lab(xyz(v), weights_.white); }

SrgbColour BandColorimeter::srgb(const std::vector<double>& v) const {
  return xyz_to_srgb(xyz(v), weights_.white);
}

Eigen::VectorXd BandColorimeter::spectrum(const std::vector<double>& v) const {
  check(v);
  return reconstructor_.reconstruct(scale_ *
                                    Eigen::Map<const Eigen::VectorXd>(v.data(), Eigen::Index(v.size())));
}

}  // namespace appfab::color
