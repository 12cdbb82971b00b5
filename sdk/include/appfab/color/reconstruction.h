// Spectral reconstruction: a reflectance spectrum from a few band reflectances (spec §3.7.1: "eigen-
// spectral reflectance functions" trained on measured spectra, Park et al. 2007), by either
//   kBasis  — a low-dimensional linear basis: the mean m and the first k principal components B of
//             the training spectra (centred PCA), coefficients by least squares on the bands:
//             r = m + B (H B)⁺ (v − H m);
//   kWiener — Wiener (linear minimum mean-square error) estimation with the training spectra's mean
//             and covariance K and white band noise of variance σ²:
//             r = m + K Hᵀ (H K Hᵀ + σ² I)⁻¹ (v − H m).
// Both are affine in the band values v: reconstruct(v) = offset + matrix · v.
//
// Contract
//   train(H, training, options): training is grid × n (n >= 2 spectra on H's wavelengths),
//   finite. basis_size k in [1, min(bands, n − 1)] (0 = the number of bands); noise_variance σ² >= 0
//   and finite (Wiener's K is regularised by σ², σ² = 0 needs H K Hᵀ invertible).
//   Error(kInvalidArgument) naming the field for bad options or sizes; Error(kNumerical) when H B
//   (basis) or H K Hᵀ + σ² I (Wiener) is singular (condition number > 1e12).
//   condition_number(): cond₂(H B) for kBasis (the noise amplification from band values to basis
//   coefficients), cond₂(H K Hᵀ + σ² I) for kWiener; stated in reports (docs/colour.md).
//   With k = bands, a basis spectrum m + B e_i round-trips exactly (to rounding).
//   reconstruct(v) has num_bands() values (Error(kInvalidArgument) otherwise); the result may hold
//   small negative values (not clipped: the map stays affine; clip_non_negative clips a copy).
//   default_method: chosen by measurement (docs/colour.md, bench_color_reconstruction).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <string_view>

#include "appfab/color/band_responses.h"

namespace appfab::color {

enum class ReconstructionMethod { kBasis, kWiener };

std::string_view method_name(ReconstructionMethod m);  // "basis", "wiener"
// "basis" | "wiener"; Error(kInvalidArgument) naming the value otherwise.
ReconstructionMethod parse_method(std::string_view name);

struct ReconstructionOptions {
  ReconstructionMethod method = ReconstructionMethod::kBasis;
  int basis_size = 0;            // kBasis: k (0 = number of bands)
  double noise_variance = 1e-5;  // kWiener: σ² of each band value (reflectance²); 1e-5 ≈ 0.3 % noise
  void validate() const;
};

class Reconstructor {
 public:
  static Reconstructor train(const BandResponses& responses, const Eigen::MatrixXd& training,
                             const ReconstructionOptions& options = {});

  Eigen::VectorXd reconstruct(const Eigen::VectorXd& band_values) const;
  // Same, into `out` (grid size), from band_values (num_bands()); no allocation.
  void reconstruct(const double* band_values, double* out) const;

  const BandResponses& responses() const { return responses_; }
  const ReconstructionOptions& options() const { return options_; }
  std::size_t num_bands() const { return responses_.num_bands(); }
  const std::vector<double>& wavelengths_nm() const { return responses_.wavelengths_nm; }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::MatrixXd& basis() const { return basis_; }  // grid × k (kBasis; principal axes)
  const Eigen::VectorXd& offset() const { return offset_; }
  const Eigen::MatrixXd& matrix() const { return matrix_; }  // grid × bands
  double condition_number() const { return condition_; }

 private:
  BandResponses responses_;
  ReconstructionOptions options_;
  Eigen::VectorXd mean_, offset_;
  Eigen::MatrixXd basis_, matrix_;
  double condition_ = 0.0;
};

Eigen::VectorXd clip_non_negative(const Eigen::VectorXd& r);

}  // namespace appfab::color
