#include "appfab/recipe/color.h"

#include "appfab/color/band_responses.h"
#include "appfab/color/cie.h"
#include "appfab/color/reflectance_sets.h"
#include "appfab/core/bands.h"
#include "appfab/core/error.h"
#include "appfab/optics/fresnel.h"
#include "appfab/optics/rho_table.h"

namespace appfab::recipe {

// Inside-to-inside ρ to the diffuse reflectance seen from air at normal incidence (color.h).
double RecipeColorModel::reflectance_per_rho(double eta) {
  return optics::fresnel_transmittance(1.0, eta, 1.0) * optics::rho_exit_normalization(eta);
}

namespace {
const color::Reconstructor& checked(const fit::PigmentSet& pigments, const fit::ForwardModel& model,
                                    const color::Reconstructor& r) {
  pigments.validate();
  model.validate();
  check_band_centres(pigments.band_centres_nm, "pigments", r.responses().band_centres_nm, "band responses");
  return r;
}
}  // namespace

RecipeColorModel::RecipeColorModel(const fit::PigmentSet& pigments, const fit::ForwardModel& model,
                                   const color::Reconstructor& reconstructor,
                                   const color::Spectrum& illuminant)
    : pigments_(pigments),
      model_(model),
      colorimeter_(checked(pigments, model, reconstructor), illuminant, reflectance_per_rho(model.eta)) {}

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

color::Xyz RecipeColorModel::xyz_from_rho(const double* rho) const { return colorimeter_.xyz(rho); }

color::Lab RecipeColorModel::lab_from_rho(const std::vector<double>& rho) const {
  if (rho.size() != num_bands())
    throw Error(ErrorCode::kInvalidArgument, "rho: " + std::to_string(rho.size()) +
                                                 " bands given, the pigments have " +
                                                 std::to_string(num_bands()));
  return colorimeter_.lab(rho);
}

color::Lab RecipeColorModel::lab(const std::vector<double>& c, double thickness_mm) const {
  return lab_from_rho(rho(c, thickness_mm));
}

color::Lab RecipeColorModel::lab(const Recipe& r) const {
  return lab(pigments_.concentration_vector(r.concentrations), r.thickness_mm);
}

color::SrgbColour RecipeColorModel::srgb(const std::vector<double>& c, double thickness_mm) const {
  return colorimeter_.srgb(rho(c, thickness_mm));
}

Eigen::VectorXd RecipeColorModel::spectrum(const std::vector<double>& c, double thickness_mm) const {
  return colorimeter_.spectrum(rho(c, thickness_mm));
}

}  // namespace appfab::recipe
