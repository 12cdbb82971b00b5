#include "appfab/recipe/color.h"

#include "appfab/color/band_responses.h"
#include "appfab/color/cie.h"
#include "appfab/color/reflectance_sets.h"
#include "appfab/core/bands.h"
#include "appfab/core/error.h"

namespace appfab::recipe {

RecipeColorModel::RecipeColorModel(const fit::PigmentSet& pigments, const fit::ForwardModel& model,
                                   const color::Reconstructor& reconstructor,
                                   const color::Spectrum& illuminant)
    : pigments_(pigments), model_(model), reconstructor_(reconstructor) {
  pigments_.validate();
  model_.validate();
  check_band_centres(pigments_.band_centres_nm, "pigments", reconstructor_.responses().band_centres_nm,
                     "band responses");
  weights_ = color::tristimulus_weights(illuminant, reconstructor_.wavelengths_nm());
  const Eigen::Index n = Eigen::Index(weights_.wx.size());
  Eigen::Matrix<double, 3, Eigen::Dynamic> W(3, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    W(0, j) = weights_.wx[std::size_t(j)];
    W(1, j) = weights_.wy[std::size_t(j)];
    W(2, j) = weights_.wz[std::size_t(j)];
  }
  // XYZ = W r, r = o + R ρ (reconstruction.h): both linear, folded once.
  xyz_matrix_ = W * reconstructor_.matrix();
  xyz_offset_ = W * reconstructor_.offset();
}

RecipeColorModel RecipeColorModel::with_defaults(const fit::PigmentSet& pigments,
                                                 const fit::ForwardModel& model,
                                                 std::string_view illuminant) {
  const color::BandResponses h = color::gaussian_band_responses(pigments.band_centres_nm);
  return RecipeColorModel(pigments, model, color::default_reconstructor(h), color::illuminant(illuminant));
}

std::vector<double> RecipeColorModel::rho(const std::vector<double>& c, double thickness_mm) const {
  std::vector<double> out(num_bands());
  for (std::size_t b = 0; b < out.size(); ++b) {
    const fit::MixedParameters m = pigments_.mix(c, b);                 // eq. 3.13
    out[b] = model_.rho(m.albedo(), m.sigma_t_per_mm(), thickness_mm);  // eq. 3.2
  }
  return out;
}

color::Xyz RecipeColorModel::xyz_from_rho(const double* rho) const {
  const Eigen::Map<const Eigen::VectorXd> v(rho, xyz_matrix_.cols());
  const Eigen::Vector3d x = xyz_offset_ + xyz_matrix_ * v;
  return {x(0), x(1), x(2)};
}

color::Lab RecipeColorModel::lab_from_rho(const std::vector<double>& rho) const {
  if (rho.size() != num_bands())
    throw Error(ErrorCode::kInvalidArgument, "rho: " + std::to_string(rho.size()) +
                                                 " bands given, the pigments have " +
                                                 std::to_string(num_bands()));
  return color::xyz_to_lab(xyz_from_rho(rho.data()), weights_.white);
}

color::Lab RecipeColorModel::lab(const std::vector<double>& c, double thickness_mm) const {
  return lab_from_rho(rho(c, thickness_mm));
}

color::Lab RecipeColorModel::lab(const Recipe& r) const {
  return lab(pigments_.concentration_vector(r.concentrations), r.thickness_mm);
}

color::SrgbColour RecipeColorModel::srgb(const std::vector<double>& c, double thickness_mm) const {
  const std::vector<double> r = rho(c, thickness_mm);
  return color::xyz_to_srgb(xyz_from_rho(r.data()), weights_.white);
}

Eigen::VectorXd RecipeColorModel::spectrum(const std::vector<double>& c, double thickness_mm) const {
  const std::vector<double> r = rho(c, thickness_mm);
  return reconstructor_.reconstruct(Eigen::Map<const Eigen::VectorXd>(r.data(), Eigen::Index(r.size())));
}

}  // namespace appfab::recipe
