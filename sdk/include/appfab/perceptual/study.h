// The perceptual recipe on the §3.9.1 synthetic study's targets: §3.5.4 (F) against §3.10 (F̃).
//
// Contract
//   run_study(): with the "true" pigment set (Table A.3 by default) synthesise the §3.5.1 database
//   and `targets` targets by Monte Carlo with the seeds fit::run_study uses (so the targets are those
//   of `appfab bench validate` with the same options), estimate the global pigments from the database
//   alone (§3.5.3), and per target compute the §3.5.4 recipe (linear guess, then LM on F) and the
//   perceptual recipe (LM on F̃ from the §3.5.4 recipe). Each recipe is scored
//     predicted: F̃ (eq. 3.19) and F (eq. 3.14) between the target and the recipe's prediction under the
//                estimated pigments — what the optimisers minimise;
//     measured:  the replica made with the TRUE pigments and measured by MC like the target: F̃ between
//                the two measurements (both extrapolated by their own unconstrained fit), and ΔE00 of ρ̄
//                under D65, A and the chosen illuminant;
//   plus the replica's ρ̄ and wall/CPU seconds per recipe. Progress on stderr.
//   write_study_report(): perceptual.md (tables) and perceptual_swatches.png (per target, one row:
//   target | §3.5.4 replica | perceptual replica, the measured ρ̄ as sRGB under the chosen illuminant,
//   adapted to D65 for display) into `folder`.
//   Errors: as the functions it calls; Error(kInvalidArgument) naming a bad option.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "appfab/fit/validation.h"
#include "appfab/perceptual/distance.h"

namespace appfab::perceptual {

struct StudyOptions {
  fit::SynthOptions synth;
  int targets = 14;            // §3.9.1
  double thickness_mm = 30.0;  // §3.9.1
  double rho_weight = fit::kDefaultRhoWeight;
  fit::SingleFitOptions single;
  fit::PigmentFitOptions pigment_fit;
  fit::MixtureOptions mixture;
  PerceptualOptions perceptual;
  void validate() const;
};

struct RecipeOutcome {
  std::map<std::string, double> recipe;
  PerceptualDistance predicted;                 // F̃, target vs prediction
  fit::Distance predicted_f;                    // F (Σ over bands)
  PerceptualDistance measured;                  // F̃, target vs MC replica
  std::map<std::string, double> rho_delta_e00;  // measured ρ̄, per illuminant
  std::vector<double> replica_rho;              // measured ρ̄ of the replica, per band
  double seconds = 0, cpu_seconds = 0;
};

struct TargetOutcome {
  std::string name;
  std::map<std::string, double> truth;
  std::vector<double> rho;  // measured ρ̄ of the target
  RecipeOutcome global, perceptual;
};

struct StudyResult {
  fit::PigmentSet truth, estimated;
  std::vector<std::string> illuminants;  // of rho_delta_e00 (report_illuminants)
  std::vector<TargetOutcome> targets;
  double total_seconds = 0;
};

StudyResult run_study(const fit::PigmentSet& truth, const StudyOptions& options);

void write_study_report(const StudyResult& result, const StudyOptions& options, const std::string& folder,
                        const std::string& command);

}  // namespace appfab::perceptual
