// Pigment parameter estimation over a database: global (spec §3.5.3, eq. 3.11–3.13) and local
// (§3.6, eq. 3.15).
//
// Contract
//   prepare_database(): runs the single-material fit (§3.5.2) on every sample, keeps each band's
//   fit range and BandTarget, the concentration matrix C (eq. 3.11; base included) and the
//   confidences z (eq. 3.10, per band over the database). Every sample must have the model's eta
//   (ForwardModel::at_eta of the samples' index; Error(kInvalidArgument) naming the first sample that
//   differs), and the pigment fits below refuse a model of another eta than the database's.
//   fit_global_pigments(): per band, Σ minimising Σ_m z_m F_m (eq. 3.13 with the z weights of §3.5.2)
//   under the linear model σs_m = Σ_p c_mp σs_p, σt_m = Σ_p c_mp σt_p, with σs_p, σa_p >= 0 (so
//   0 <= α_m <= 1). Staged as §3.5.3: (1) base + white on the "white" dilution set, (2) each colour
//   pigment on its own dilution set with white and base held; each stage starts from a linear
//   least-squares fit (the spec's "line fit") of the stage's free parameters to the single-material
//   σs, σa of its set (clamped to >= 0); (3) unless options.joint_refine is false, one joint pass
//   over every sample with every component free. Components no staged set covers are initialised
//   by the joint linear fit. Bands, and the samples inside each band's cost, run in parallel
//   (options.threads); results do not depend on the thread count.
//   fit_local_pigments(): eq. 3.15 — the same objective with per-sample, per-band weights
//   (w_m^λ + k_reg), every component free, started from `start`.
//   Errors: Error(kInvalidArgument) naming the option, or when the database lacks a sample for a
//   component (a column of C that is all zero); Error(kNumerical) when Ceres fails.
#pragma once

#include <string>
#include <vector>

#include "appfab/fit/pigments.h"
#include "appfab/fit/single.h"

namespace appfab::fit {

struct PreparedDatabase {
  std::vector<std::string> components;
  std::string base;
  std::vector<double> band_centres_nm;
  std::vector<std::string> names, dilution_sets;
  std::vector<std::vector<double>> c;            // [m][p], eq. 3.11's C
  std::vector<std::vector<BandTarget>> targets;  // [m][band]
  std::vector<MaterialFit> singles;              // §3.5.2 fits
  std::vector<std::vector<double>> z;            // [m][band], eq. 3.10
  double eta = 1.41;                             // every sample's relative index (the model's)
  std::size_t num_samples() const { return c.size(); }
};

PreparedDatabase prepare_database(const ForwardModel& model, const Database& db,
                                  const SingleFitOptions& options);

// The database with one more measured sample (a replica: its full concentration vector c, components
// order): its single-material fit (§3.5.2) appended and the confidences z (eq. 3.10) recomputed over
// all samples. Error(kInvalidArgument) when c has the wrong length or the bands or eta differ.
PreparedDatabase with_sample(const ForwardModel& model, const PreparedDatabase& db, const Measurement& m,
                             const std::string& name, const std::string& dilution_set,
                             const std::vector<double>& c, const SingleFitOptions& options);

struct PigmentFitOptions {
  int max_iterations = 100;
  bool staged = true;          // §3.5.3 staging by dilution set
  bool joint_refine = true;    // a final pass with every component free
  bool use_confidence = true;  // weight samples by z (eq. 3.10)
  int threads = 2;             // bands, and the samples of each band, in parallel
  // λ of a ridge on the colour pigments' σs (not white's, not the base's): each adds
  // λ (c_max σs_p / σ̄s)² to the band's cost, c_max its highest concentration among the fitted samples
  // and σ̄s their mean single-fit σs — the fraction of the samples' scattering the pigment explains.
  // Strongly absorbing pigments add under 2 % of their dilution set's scattering, below the QD shape
  // mismatch, and without the ridge the fit spends their σs on that mismatch (red at 630 nm: 1341
  // /mm estimated for 170 true, docs/fit_validation.md). 0 = no prior.
  double scattering_prior = 0.0;
  void validate() const;
};

struct PigmentFitSummary {
  std::vector<std::vector<Distance>> residuals;  // [m][band] F at the fitted Σ
  std::vector<int> iterations;                   // per band, all stages
  double seconds = 0.0;
};

PigmentSet fit_global_pigments(const ForwardModel& model, const PreparedDatabase& db,
                               const PigmentFitOptions& options, PigmentFitSummary* summary = nullptr);

// eq. 3.15: weights[m][band] >= 0 (w_m^λ of eq. 3.16 scaled to a unit maximum), plus k_reg.
PigmentSet fit_local_pigments(const ForwardModel& model, const PreparedDatabase& db, const PigmentSet& start,
                              const std::vector<std::vector<double>>& weights, double k_reg,
                              const PigmentFitOptions& options, PigmentFitSummary* summary = nullptr);

// F of every sample and band under Σ (no weights).
std::vector<std::vector<Distance>> database_residuals(const ForwardModel& model, const PreparedDatabase& db,
                                                      const PigmentSet& pigments);

}  // namespace appfab::fit
