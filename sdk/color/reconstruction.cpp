#include "appfab/color/reconstruction.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "appfab/core/error.h"

namespace appfab::color {

std::string_view method_name(ReconstructionMethod m) {
  return m == ReconstructionMethod::kBasis ? "basis" : "wiener";
}

ReconstructionMethod parse_method(std::string_view name) {
  if (name == "basis") return ReconstructionMethod::kBasis;
  if (name == "wiener") return ReconstructionMethod::kWiener;
  throw Error(ErrorCode::kInvalidArgument, "method = '" + std::string(name) + "': unknown (basis or wiener)");
}

void ReconstructionOptions::validate() const {
  require(basis_size >= 0, "basis_size", basis_size, "must be >= 0 (0: the number of bands)");
  require(noise_variance >= 0 && std::isfinite(noise_variance), "noise_variance", noise_variance,
          "must be finite and >= 0");
}

namespace {
constexpr double kMaxCondition = 1e12;
double condition(const Eigen::MatrixXd& m) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(m);
  const auto& s = svd.singularValues();
  if (s.size() == 0) return std::numeric_limits<double>::infinity();
  const double lo = s(s.size() - 1);
  return lo > 0 ? s(0) / lo : std::numeric_limits<double>::infinity();
}
}  // namespace

Reconstructor Reconstructor::train(const BandResponses& responses, const Eigen::MatrixXd& training,
                                   const ReconstructionOptions& options) {
  options.validate();
  responses.validate();
  const Eigen::Index nw = Eigen::Index(responses.wavelengths_nm.size()),
                     nb = Eigen::Index(responses.num_bands());
  const Eigen::Index n = training.cols();
  if (training.rows() != nw)
    throw Error(ErrorCode::kInvalidArgument, "training: " + std::to_string(training.rows()) +
                                                 " wavelengths per spectrum, the band responses' grid has " +
                                                 std::to_string(nw));
  if (n < 2)
    throw Error(ErrorCode::kInvalidArgument,
                "training: " + std::to_string(n) + " spectra, at least 2 needed");
  if (!training.allFinite()) throw Error(ErrorCode::kInvalidArgument, "training: spectra must be finite");

  Reconstructor r;
  r.responses_ = responses;
  r.options_ = options;
  r.mean_ = training.rowwise().mean();
  const Eigen::MatrixXd centred = training.colwise() - r.mean_;
  const Eigen::MatrixXd& H = responses.H;
  if (options.method == ReconstructionMethod::kBasis) {
    const Eigen::Index k = options.basis_size == 0 ? nb : Eigen::Index(options.basis_size);
    if (k > nb || k > n - 1)
      throw Error(ErrorCode::kInvalidArgument,
                  "basis_size = " + std::to_string(k) + ": must be <= the number of bands (" +
                      std::to_string(nb) + ") and < the number of spectra (" + std::to_string(n) + ")");
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinU);
    r.basis_ = svd.matrixU().leftCols(k);  // principal axes of the training spectra
    const Eigen::MatrixXd HB = H * r.basis_;
    r.condition_ = condition(HB);
    if (!(r.condition_ <= kMaxCondition)) {
      std::ostringstream o;
      o << "spectral basis: cond(H B) = " << r.condition_
        << " (> 1e12): the bands cannot separate the basis vectors";
      throw Error(ErrorCode::kNumerical, o.str());
    }
    // Least squares: coefficients (H B)⁺ (v − H m).
    r.matrix_ = r.basis_ * HB.completeOrthogonalDecomposition().pseudoInverse();
  } else {
    const Eigen::MatrixXd K = centred * centred.transpose() / double(n - 1);
    const Eigen::MatrixXd A =
        H * K * H.transpose() + options.noise_variance * Eigen::MatrixXd::Identity(nb, nb);
    r.condition_ = condition(A);
    if (!(r.condition_ <= kMaxCondition)) {
      std::ostringstream o;
      o << "Wiener estimation: cond(H K Hᵀ + σ² I) = " << r.condition_ << " (> 1e12); raise noise_variance";
      throw Error(ErrorCode::kNumerical, o.str());
    }
    r.basis_ = Eigen::MatrixXd(nw, 0);
    r.matrix_ = (A.ldlt().solve(H * K)).transpose();  // K Hᵀ A⁻¹ (A and K symmetric)
  }
  r.offset_ = r.mean_ - r.matrix_ * (H * r.mean_);
  return r;
}

Eigen::VectorXd Reconstructor::reconstruct(const Eigen::VectorXd& v) const {
  if (v.size() != Eigen::Index(num_bands()))
    throw Error(ErrorCode::kInvalidArgument, "band values: " + std::to_string(v.size()) + " given, " +
                                                 std::to_string(num_bands()) + " bands");
  return offset_ + matrix_ * v;
}

void Reconstructor::reconstruct(const double* band_values, double* out) const {
  const Eigen::Index nb = matrix_.cols();
  Eigen::Map<const Eigen::VectorXd> v(band_values, nb);
  Eigen::Map<Eigen::VectorXd> o(out, matrix_.rows());
  o.noalias() = offset_ + matrix_ * v;
}

Eigen::VectorXd clip_non_negative(const Eigen::VectorXd& r) { return r.cwiseMax(0.0); }

}  // namespace appfab::color
