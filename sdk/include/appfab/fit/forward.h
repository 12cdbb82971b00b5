// The forward appearance model the fitter inverts (spec §3.3), and the appearance distance F of
// eq. 3.7 with the profile distance E of eq. 3.9.
//
// Contract
//   ForwardModel predicts, for reduced albedo α in (0, 1), reduced extinction σt > 0 (1/mm) and
//   thickness d (mm, > 0 or +inf): the diffuse reflectance ρ(α, σt d) from the Monte Carlo ρ table
//   (eq. 3.2, optics::RhoTable, inside-to-inside) and the bulk profile R_d^QD(α, σt, d; r) (eq. 3.1,
//   optics::qd_gaussians, 1/mm²). Both are templated so ceres::Jet differentiates through them.
//   Both use the measurement's relative index eta: ForwardModel::at_eta(eta) takes the ρ table for it
//   (optics::RhoTable::for_eta); validate() throws Error(kInvalidArgument) when the table's index
//   differs from eta (a model for 1.41 must not fit a 1.50 sample), and check_measurement() when a
//   measurement's eta differs from the model's (the fitters call both before they start).
//   The profile is that of the light source the measurement used: a pencil beam, or (source_radius_mm
//   > 0, from Measurement::fibre_diameter_mm) the §3.4 fibre as a uniformly lit disk
//   (QdGaussians::disk_profile). On dense samples the 1 mm fibre is not small against the diffusion
//   length 1/σ_tr: fitting a pencil-beam model to a fibre-lit profile steepens its first millimetres
//   and biases σt (−4 … −16 % in the reduced mean free path for σt = 10 /mm, α = 0.99–0.999, fit
//   ranges from 1.5 mm; docs/fit.md).
//
//   BandTarget prepares one measured band for the distance (with the measurement's thickness and
//   source disk, whose quadrature it prepares once): the samples of R̄_d inside the fit
//   interval [r0, r1] (positive values only; of more than max_samples every k-th is kept, a coarser
//   quadrature on the measured radii), their trapezoid weights w_i / (r1 − r0) and the
//   cube roots of the mean-normalised measured profile, (R̄_d(r_i)/μ')^(1/3), μ' = Σ w_i R̄_d(r_i) /
//   (r1 − r0). appearance_residuals() writes n + 1 residuals whose squares sum to
//     F_w = E + w_ρ (ρ − ρ̄)²,   E = 1/(r1−r0) ∫ [(R_d/μ)^(1/3) − (R̄_d/μ')^(1/3)]² dr   (eq. 3.7, 3.9)
//   with the integral as the same trapezoid rule and w_ρ = ForwardModel::rho_weight (1 is eq. 3.7's F).
//   A band without a profile (n = 0) gives F_w = w_ρ (ρ − ρ̄)². appearance_distance() reports the
//   unweighted parts, F = E + (ρ − ρ̄)².
//   Errors: Error(kInvalidArgument) naming the band and interval when fewer than 3 usable profile
//   samples fall in the interval; Error(kNumerical) when the model profile's mean is not positive.
#pragma once

#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/io/measurement.h"
#include "appfab/optics/qd.h"
#include "appfab/optics/rho_table.h"

namespace appfab::fit {

// Default w_ρ (ForwardModel::rho_weight); a constant so a default can be shown without loading the table.
inline constexpr double kDefaultRhoWeight = 100.0;

struct ForwardModel {
  const optics::RhoTable* rho_table = &optics::RhoTable::builtin();
  double eta = 1.41;  // §3.3: measured silicone index
  // Weight w_ρ of the reflectance term in what the fitters minimise, E + w_ρ (ρ − ρ̄)². w_ρ = 1 is
  // eq. 3.7 as printed; Distance always reports the unweighted parts (the spec's F). With w_ρ = 1 the
  // profile-shape mismatch of QD against transport (E ≈ 1e-3 per band on MC profiles) outweighs a 1 %
  // reflectance error ((Δρ)² ≈ 5e-5), so the fits trade ρ for shape: on the §3.9.1 study (MC, 50k
  // photons, 4 targets) the replicas' mean relative ρ error was 0.61 % at w_ρ = 1, 0.41 % at 100 and
  // 0.52 % at 1000 (mfp error 4.9 / 6.1 / 10.2 %); docs/fit_validation.md.
  double rho_weight = kDefaultRhoWeight;
  // Error(kInvalidArgument) naming the field: rho_weight finite and > 0, a table given, eta in (1, 3]
  // and the table's index equal to eta. The fitters (fit_material, prepare_database, the mixtures)
  // and appearance_distance call it.
  void validate() const;

  // The model for samples of relative index eta in (1, 3]: ρ from optics::RhoTable::for_eta(eta).
  static ForwardModel at_eta(double eta);
  // Throws naming `what` (the measurement) when its eta is not the model's.
  void check_measurement(const Measurement& m, const std::string& what) const;

  template <typename T>
  T rho(const T& albedo, const T& sigma_t_per_mm, double thickness_mm) const {
    if (std::isinf(thickness_mm)) return rho_table->rho(albedo, T(std::numeric_limits<double>::infinity()));
    return rho_table->rho(albedo, sigma_t_per_mm * thickness_mm);
  }

  // Profile at each of r_mm (1/mm²), eq. 3.1, of a pencil beam (source_radius_mm = 0) or of a
  // uniformly lit disk of source_radius_mm (the §3.4 fibre).
  template <typename T>
  void profile(const T& albedo, const T& sigma_t_per_mm, double thickness_mm, const std::vector<double>& r_mm,
               T* out, double source_radius_mm = 0.0) const {
    const auto g = optics::qd_gaussians(albedo, sigma_t_per_mm, eta, thickness_mm);
    if (source_radius_mm > 0)
      g.disk_profile(r_mm, source_radius_mm, out);
    else
      g.profile(r_mm, out);
  }
};

struct BandTarget {
  double centre_nm = 0.0;  // the measured band's centre, compared with the pigment set's (core/bands.h)
  double thickness_mm = 0.0;
  double source_radius_mm = 0.0;          // 0: pencil beam; else the fibre's disk (Measurement)
  optics::detail::DiskQuadrature disk;    // of r_mm over that disk (empty for a pencil beam)
  double rho = 0.0;                       // ρ̄
  std::vector<double> r_mm, weight;       // samples in [r0, r1] and trapezoid weights / (r1 − r0)
  std::vector<double> target_cbrt;        // (R̄_d(r_i)/μ')^(1/3)
  std::vector<double> target_cbrt_sigma;  // its 1σ from profile_sigma: (R̄/μ')^(1/3) σ_i / (3 R̄_i)
  double rho_sigma = 0.0;                 // 1σ of ρ̄
  std::array<double, 2> range_mm{0, 0};
  int num_residuals() const { return static_cast<int>(r_mm.size()) + 1; }
};

// Builds the target of band `band` of `m` over range_mm (inclusive). `what` names the measurement in
// errors ("'M.json' band 2").
// Of more than max_samples samples (0 = no limit, else >= 3) every k-th is kept, and the last.
BandTarget make_band_target(const Measurement& m, std::size_t band, std::array<double, 2> range_mm,
                            const std::string& what, int max_samples = 48);

// Residuals of F (eq. 3.7) for parameters (α, σt): out has target.num_residuals() entries.
template <typename T>
void appearance_residuals(const ForwardModel& model, const BandTarget& target, const T& albedo,
                          const T& sigma_t_per_mm, T* out) {
  const std::size_t n = target.r_mm.size();
  out[n] =
      std::sqrt(model.rho_weight) * (model.rho(albedo, sigma_t_per_mm, target.thickness_mm) - T(target.rho));
  if (n == 0) return;
  if (target.source_radius_mm > 0)
    optics::qd_gaussians(albedo, sigma_t_per_mm, model.eta, target.thickness_mm)
        .disk_profile(target.disk, n, out);
  else
    model.profile(albedo, sigma_t_per_mm, target.thickness_mm, target.r_mm, out);
  T mu(0.0);
  for (std::size_t i = 0; i < n; ++i) mu += target.weight[i] * out[i];
  using std::cbrt;
  using std::sqrt;
  if (!(optics::detail::value_of(mu) > 0)) {
    for (std::size_t i = 0; i < n; ++i) out[i] = T(1.0);  // no profile at all: maximal shape distance
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const T ratio = out[i] / mu;
    const T c = optics::detail::value_of(ratio) > 0 ? cbrt(ratio) : T(0.0);
    out[i] = sqrt(target.weight[i]) * (c - target.target_cbrt[i]);
  }
}

struct Distance {
  double total = 0.0, rho = 0.0, shape = 0.0;  // F, (ρ − ρ̄)², E
};

Distance appearance_distance(const ForwardModel& model, const BandTarget& target, double albedo,
                             double sigma_t_per_mm);

}  // namespace appfab::fit
