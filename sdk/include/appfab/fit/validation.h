// The synthetic study of spec §3.9.1 (and the naive baseline of Fig. 3.11), end to end on Monte Carlo
// measurements with known ground truth.
//
// Contract
//   run_study(): with the "true" pigment set (Table A.3 by default), synthesise the §3.5.1 database
//   (21 samples) and `targets` targets by MC (synthetic.h), estimate the global pigments from the
//   database alone (§3.5.3), compute for every target a global recipe (§3.5.4), a local one (§3.6)
//   and the naive "fit the parameters directly" recipe (the linear guess alone, Fig. 3.11), make each
//   replica with the TRUE pigment set and measure it by MC like the target. Per target and method:
//     rho_error_measured  mean over bands of |ρ̄_rep − ρ̄_tgt| / ρ̄_tgt (MC measurements, noise included)
//     rho_error_exact     the same with the exact ρ of the true parameters (ρ table, eq. 3.2)
//     mfp_error           mean over bands of |ℓ_rep − ℓ_tgt| / ℓ_tgt, ℓ = 1/σt (reduced mean free path,
//                         true parameters)
//     distance            Σ_λ F between the target's and the replica's MC measurements (eq. 3.7 with
//                         the target's fit range; ρ part + shape part)
//     predicted           Σ_λ F between the target and the fitter's prediction (what it believes)
//   and per target its noise floor (target_rho_noise: the target's own ρ̄ against the exact ρ),
//   plus timings (wall and process CPU seconds) of the pigment estimation and of each recipe. Progress
//   on stderr.
//   write_study_report(): a Markdown table and an SVG plot per band count into `folder`.
//   Errors: as the functions it calls; Error(kInvalidArgument) naming a bad option.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "appfab/fit/mixture.h"
#include "appfab/fit/synthetic.h"

namespace appfab {
class BlockExecutor;
}

namespace appfab::fit {

struct StudyOptions {
  SynthOptions synth;          // photons per band etc.; seed for everything
  int targets = 14;            // §3.9.1
  double thickness_mm = 30.0;  // §3.9.1: "a thickness of 30 scene units"
  bool local = true;
  double rho_weight = kDefaultRhoWeight;  // w_ρ of every fit (forward.h)
  // Photons per band of the targets and replicas (0: synth.photons). Their ρ̄ noise is the floor of
  // the ρ error (a recipe matches the target's noisy ρ̄), so the targets may be measured longer than
  // the 21 database samples.
  std::uint64_t target_photons = 0;
  // §3.9.2: "the local method training database also includes the replicas fabricated using the
  // global method" — each target's local recipe is fitted on the database plus its global replica.
  bool local_adds_global_replica = true;
  SingleFitOptions single;
  PigmentFitOptions pigment_fit;
  LocalOptions local_options;
  MixtureOptions mixture;
  // Who makes the blocks (database samples, targets, then each target's recipes and replicas):
  // nullptr = this process; an MPI executor (sdk/mpi) spreads them over a job. The study's results
  // do not depend on it (core/blocks.h); its timings are each process's own.
  const BlockExecutor* executor = nullptr;
  void validate() const;
};

struct MethodOutcome {
  std::map<std::string, double> recipe;
  double rho_error_measured = 0, rho_error_exact = 0, mfp_error = 0;
  Distance distance, predicted;
  double seconds = 0, cpu_seconds = 0;  // wall clock and process CPU (all threads)
};

struct TargetOutcome {
  std::string name;
  // The noise floor: mean over bands of |ρ̄_tgt − ρ_tgt| / ρ_tgt, the target's MC measurement against
  // the exact ρ of its true parameters. A recipe that reproduced ρ̄_tgt exactly would have this
  // rho_error_exact.
  double target_rho_noise = 0;
  int local_accepted_round = 0;  // LocalResult::accepted_round (0: the global recipe kept)
  std::map<std::string, double> truth;
  MethodOutcome naive, global, local;
};

struct StudyResult {
  PigmentSet truth, estimated;
  std::vector<TargetOutcome> targets;
  double pigment_seconds = 0, synth_seconds = 0, pigment_cpu_seconds = 0, total_seconds = 0;
  int database_samples = 0;
  PigmentFitSummary pigment_summary;
};

StudyResult run_study(const PigmentSet& truth, const StudyOptions& options);

// Distance of eq. 3.7 between two measurements of one sample geometry (bands paired by index, the
// profile of `b` interpolated at the r of `a`'s target).
Distance measured_distance(const BandTarget& a, const BandMeasurement& b);

void write_study_report(const StudyResult& result, const StudyOptions& options, const std::string& folder,
                        const std::string& command);

}  // namespace appfab::fit
