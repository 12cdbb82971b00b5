// Single-material fit (spec §3.5.2): per band, the reduced albedo α and extinction σt (1/mm) that
// minimise F of eq. 3.7 for one Measurement; the fitting interval; the confidence z of eq. 3.10.
//
// Contract
//   find_fit_range(): the interval [r0, r1] of eq. 3.9: a band's fit_range_mm (the manual override of
//   §3.5.2, or the range appfab measure stored) as given, else optics::find_fit_range over the band's
//   profile (optics/fit_range.h: the rule, its defaults and why, shared with the calibration
//   pipeline). Where the line does not fit within tolerance at the shortest window allowed, that
//   window is used (the fit can still go on; BandFit::range_found says so).
//   initial_guess(): α from ρ(α, σt d) = ρ̄ with d = ∞, σt from the slope s = −√(σa/D) of that line
//   (D = 1/(3σt), so σt = |s| / √(3(1 − α))), then init_iterations − 1 more rounds with the measured d.
//   fit_material(): Levenberg–Marquardt (Ceres) on eq. 3.7 from the initial guess, with bounds
//   α ∈ [1e-6, 1 − 1e-9], σt ∈ [1e-6, 1e6] 1/mm. Returns per band α, σt, σs = ασt, σa = (1−α)σt, the
//   residual F and its parts, the range, the iterations and Ceres' termination message, and the
//   1σ of α and σt that the measurement's noise (profile_sigma, rho_sigma) leaves in the fit: the
//   linearised covariance (JᵀJ)⁻¹ JᵀSJ (JᵀJ)⁻¹ at the optimum (S: the residuals' noise variances).
//   It is the per-fit counterpart of eq. 3.10's confidence, which needs a database of residuals.
//   confidence(): eq. 3.10, z_m = min(μ_d / (d_m − d_75% + μ_d), 1), with μ_d the median and d_75% the
//   75th percentile of the residuals of one band over the database; z = 1 where the denominator is
//   not positive. Errors: Error(kInvalidArgument) naming the option, or naming the measurement and
//   band when a band has too few usable profile samples; Error(kNumerical) when Ceres fails.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "appfab/fit/forward.h"
#include "appfab/io/measurement.h"
#include "appfab/optics/fit_range.h"

namespace appfab::fit {

// The one §3.5.2 fitting-range rule (optics/fit_range.h), as the fitter's options.
using FitRangeOptions = optics::FitRangeOptions;

struct LineFit {
  double slope = 0.0, intercept = 0.0, rms = 0.0;
};
// Least-squares line y = intercept + slope x; Error(kInvalidArgument) for fewer than 2 points.
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

// Error(kInvalidArgument) naming the band when it has fewer than options.min_samples usable samples.
// found (optional) tells whether the window met the tolerance (true for a stored range).
std::array<double, 2> find_fit_range(const BandMeasurement& band, const FitRangeOptions& options,
                                     bool* found = nullptr);

struct SingleFitOptions {
  FitRangeOptions range;
  int init_iterations = 4;  // §3.5.2: "usually converges after 3–5 iterations"
  int max_iterations = 100;
  bool optimise = true;  // false: initial guess only
  int threads = 2;       // bands (fit_material) or samples (prepare_database) in parallel
  void validate() const;
};

struct BandFit {
  double centre_nm = 0.0;
  double albedo = 0.0, sigma_t_per_mm = 0.0;
  double sigma_s_per_mm() const { return albedo * sigma_t_per_mm; }
  double sigma_a_per_mm() const { return (1.0 - albedo) * sigma_t_per_mm; }
  double initial_albedo = 0.0, initial_sigma_t_per_mm = 0.0;
  // 1σ of α and σt that the measurement's noise leaves (linearised at the optimum; +inf where the
  // fit does not determine them). On thin slabs 1 − α is poorly determined: albedo_sigma / (1 − α)
  // says how poorly.
  double albedo_sigma = 0.0, sigma_t_sigma_per_mm = 0.0;
  Distance residual;
  std::array<double, 2> range_mm{0, 0};
  bool range_found = true;  // false: the line rule was not met at the shortest window (see find_fit_range)
  int iterations = 0;
  std::string termination;
};

struct MaterialFit {
  std::string sample;
  double thickness_mm = 0.0;
  std::vector<BandFit> bands;
};

// The initial guess of §3.5.2 for one band (albedo, sigma_t_per_mm).
std::array<double, 2> initial_guess(const ForwardModel& model, const Measurement& m, std::size_t band,
                                    std::array<double, 2> range_mm, int iterations);

MaterialFit fit_material(const ForwardModel& model, const Measurement& m, const SingleFitOptions& options);

// Eq. 3.10 over one band's residuals d_m (all >= 0).
std::vector<double> confidence(const std::vector<double>& residuals);

}  // namespace appfab::fit
