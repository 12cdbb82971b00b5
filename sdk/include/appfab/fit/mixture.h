// Mixture optimisation (spec §3.5.4, eq. 3.14) and the local method's re-weighted loop (§3.6,
// eq. 3.15–3.17): from a target measurement and a pigment set, the concentrations that reproduce it.
//
// Contract
//   Concentrations are weight fractions of the pigments (the base is 1 − their sum), each in
//   [0, max_fraction] (the 5 % master batch limit of §3.8 unless MixtureOptions says otherwise).
//   linear_mixture(): the initial guess of §3.5.4 — non-negative, bounded least squares for c in
//   c^T Σ = Σ̂, Σ̂ the single-material fit (σs, σt per band) of the target, each equation divided by
//   its Σ̂ entry (relative error), solved with Ceres under the bounds. This alone is the naive
//   "fit the parameters directly" baseline of Fig. 3.11.
//   optimise_mixture(): minimises Σ_λ F_λ (eq. 3.14) over c from `start` with the same bounds
//   (Levenberg–Marquardt, Ceres). `targets` holds one BandTarget per band of the target measurement.
//   predict(): ρ and the profile of a recipe per band under Σ (what `appfab recipe predict` writes).
//   mixture_similarity(): eq. 3.17, normalize(c1) · normalize(c2) over the pigments (base excluded);
//   0 when either has no pigment. local_weights(): eq. 3.16, w_m = z_m · D(c, c_m), scaled so the
//   largest weight of each band is 1 (the "unit maximum" k_reg is relative to).
//   local_recipe(): §3.6 — up to max_iterations rounds of fit_local_pigments (weights from the
//   current recipe, k_reg) then optimise_mixture with the local Σ, starting from the global recipe;
//   stops early when no concentration changes by more than tolerance × the largest concentration.
//   A round is never accepted when it makes the distance worse: every candidate (the global recipe,
//   each round's) is scored by F of eq. 3.14 under the local Σ fitted around it (the weights of that
//   candidate), and the result is the best-scored candidate with its Σ (LocalResult::accepted_round;
//   0 = the global recipe stands) — one more eq. 3.15 fit than rounds when the loop does not converge.
//   Errors: Error(kInvalidArgument) naming the option, or naming the first band whose centre differs
//   (by more than kBandCentreToleranceNm, core/bands.h) between the target and Σ, or, for
//   local_recipe, between Σ and the database; Error(kNumerical) when Ceres fails.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "appfab/fit/global.h"
#include "appfab/fit/pigments.h"
#include "appfab/fit/single.h"

namespace appfab::fit {

struct MixtureOptions {
  double max_fraction = 0.05;  // §3.8 master batch
  int max_iterations = 200;
  int threads = 2;  // bands evaluated in parallel; results do not depend on it
  void validate() const;
};

struct MixtureResult {
  std::vector<double> c;                 // full vector, components order, base = 1 − sum
  std::map<std::string, double> recipe;  // pigments only
  std::vector<Distance> bands;           // F per band at c
  Distance total;                        // Σ over bands (eq. 3.14)
  int iterations = 0;
  std::string termination;
};

std::vector<BandTarget> band_targets(const Measurement& target, const MaterialFit& fit);

MixtureResult linear_mixture(const ForwardModel& model, const PigmentSet& pigments,
                             const MaterialFit& target_fit, const std::vector<BandTarget>& targets,
                             const MixtureOptions& options);

MixtureResult optimise_mixture(const ForwardModel& model, const PigmentSet& pigments,
                               const std::vector<BandTarget>& targets, const std::vector<double>& start,
                               const MixtureOptions& options);

// Distances of a given full concentration vector.
MixtureResult evaluate_mixture(const ForwardModel& model, const PigmentSet& pigments,
                               const std::vector<BandTarget>& targets, const std::vector<double>& c);

struct BandPrediction {
  double centre_nm = 0.0;
  double albedo = 0.0, sigma_t_per_mm = 0.0, sigma_s_per_mm = 0.0, sigma_a_per_mm = 0.0;
  double rho = 0.0;
  std::vector<double> r_mm, profile;  // 1/mm²
};
std::vector<BandPrediction> predict(const ForwardModel& model, const PigmentSet& pigments,
                                    const std::vector<double>& c, double thickness_mm,
                                    const std::vector<double>& r_mm);

// The measurement a prediction stands for (what `appfab recipe predict` writes): ρ and the profile
// per band, profile_sigma = relative_sigma × the profile, rho_sigma given; a pencil-beam profile.
Measurement predicted_measurement(const std::vector<BandPrediction>& bands, const std::string& sample,
                                  double thickness_mm, double eta, double relative_sigma = 0.0,
                                  double rho_sigma = 0.0);

double mixture_similarity(const PigmentSet& pigments, const std::vector<double>& c1,
                          const std::vector<double>& c2);
std::vector<std::vector<double>> local_weights(const PigmentSet& pigments, const PreparedDatabase& db,
                                               const std::vector<double>& c);

struct LocalOptions {
  double k_reg = 1e-4;     // §3.6: "around 1e-4 relative to a unit maximum"
  int max_iterations = 5;  // §3.6
  double tolerance = 1e-3;
  PigmentFitOptions pigment_fit;
  MixtureOptions mixture;
  void validate() const;
};

struct LocalResult {
  MixtureResult mixture;
  PigmentSet pigments;  // the local Σ of the last round
  int rounds = 0;
  std::vector<double> distance_per_round;  // eq. 3.14 after each round's mixture optimisation
  // Scores of the candidates: [0] the global recipe, [k] round k's, each F under the local Σ fitted
  // around it; `mixture` is the candidate of the lowest (accepted_round: 0 = the global recipe kept).
  std::vector<double> score_per_round;
  int accepted_round = 0;
};

LocalResult local_recipe(const ForwardModel& model, const PreparedDatabase& db, const PigmentSet& global,
                         const std::vector<BandTarget>& targets, const MixtureResult& global_recipe,
                         const LocalOptions& options);

}  // namespace appfab::fit
