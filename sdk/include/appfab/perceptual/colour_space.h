// The colour space of the perceptual distance (spec §3.7.1, §3.10): per-band reflectances of a
// measurement's bands → spectral reflectance → CIE XYZ under an illuminant → CIELAB, and CIEDE2000,
// built on the colour library (appfab/color).
//
// Contract
//   check_illuminant(name): Error(kInvalidArgument) naming it unless it is "D65", "A" or
//   "planck:<kelvin>" with a temperature > 0 (the colour library's parser decides).
//   colour_space(name, band_centres_nm, eta): band values v are the ρ table's inside-to-inside
//   reflectances (a measurement's ρ̄, a recipe's ρ); their colour is that of the diffuse reflectance
//   seen from air, F_t(0) (1 − 2C1(1/η)) v (recipe::RecipeColorModel::reflectance_per_rho, 0.895 at
//   η = 1.41), as for the colour of a recipe. to_lab(v) reconstructs that spectrum (one value per
//   centre, in the order given; Gaussian bands and the colour library's default reconstruction,
//   color::BandColorimeter) and returns its CIELAB under the illuminant (CIE 1931 2° observer, white = the
//   perfect diffuser under the same illuminant); delta_e is CIEDE2000 (Sharma, Wu, Dalal 2005). Values
//   outside [0, 1] are converted as they stand (the profile colours of eq. 3.20 may exceed the white level).
//   report_illuminants(chosen): "D65", "A" and `chosen`, each once, in that order — the illuminants
//   a perceptual recipe reports ΔE00 of ρ under.
//   rho_delta_e00(): DE00 between the ρ a recipe (full concentration vector c under `pigments`)
//   predicts at the target's thickness (eq. 3.2) and the target's measured ρ̄, in `colour`.
//   Errors: Error(kInvalidArgument) naming the illuminant, or the band whose centre differs between
//   the pigments and the target; what the colour library throws for band centres it cannot use.
#pragma once

#include <string>
#include <vector>

#include "appfab/fit/forward.h"
#include "appfab/fit/pigments.h"
#include "appfab/io/measurement.h"
#include "appfab/perceptual/distance.h"

namespace appfab::perceptual {

void check_illuminant(const std::string& name);

ColourSpace colour_space(const std::string& illuminant, const std::vector<double>& band_centres_nm,
                         double eta = 1.41);

std::vector<std::string> report_illuminants(const std::string& chosen);

double rho_delta_e00(const fit::ForwardModel& model, const fit::PigmentSet& pigments,
                     const std::vector<double>& c, const Measurement& target, const ColourSpace& colour);

}  // namespace appfab::perceptual
