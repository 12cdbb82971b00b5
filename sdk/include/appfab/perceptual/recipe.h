// Perceptual recipes (spec §3.10, eq. 3.18): the pigment concentrations that minimise the perceptual
// distance F̃ (eq. 3.19, 3.20) to a target instead of the band-wise F of eq. 3.14.
//
// Contract
//   optimise_perceptual(): over the pigment fractions (base = 1 − their sum), each in
//   [0, mixture.max_fraction] as the §3.5.4 recipe (fit/mixture.h), Levenberg–Marquardt (Ceres;
//   the Jacobian: ρ and R_d exact by ceres::Jet, chained through the linear mixing, the colour space by
//   central differences) on the residuals of perceptual_residuals() from `start` (a full
//   concentration vector; clamped into the bounds), typically the §3.5.4 recipe. LM only accepts
//   steps that lower F̃, so the result's F̃ is never above the start's. The result carries F̃ and
//   its parts, F of eq. 3.14 (Σ_λ over `band_targets`, unweighted parts as fit::Distance) and per
//   band, the iterations and Ceres' termination message.
//   Errors: Error(kInvalidArgument) naming the option or the band whose centre differs between the
//   pigment set and the target; Error(kNumerical) when Ceres fails.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "appfab/fit/mixture.h"
#include "appfab/perceptual/distance.h"

namespace appfab::perceptual {

struct PerceptualRecipe {
  std::vector<double> c;                 // full vector, components order, base = 1 − sum
  std::map<std::string, double> recipe;  // pigments only
  PerceptualDistance distance;           // F̃ at c
  PerceptualDistance start_distance;     // F̃ at the (clamped) start
  fit::Distance appearance;              // F of eq. 3.14 at c (Σ over bands)
  std::vector<fit::Distance> bands;      // F per band at c
  int iterations = 0;
  std::string termination;
};

PerceptualRecipe optimise_perceptual(const fit::ForwardModel& model, const fit::PigmentSet& pigments,
                                     const PerceptualTarget& target, const ColourSpace& colour,
                                     const std::vector<fit::BandTarget>& band_targets,
                                     const std::vector<double>& start, const fit::MixtureOptions& mixture,
                                     const PerceptualOptions& options);

}  // namespace appfab::perceptual
