// Internal: Ceres costs under the linear mixing model (eq. 3.13, 3.14). The residuals of F (eq. 3.7)
// depend on the mixture only through (α, σt); they are differentiated once with a 2-dimensional
// ceres::Jet and chained analytically to the mixing parameters:
//   σs = s0 + Σ_k x_k u_k,  σa = a0 + Σ_k x_k v_k,  σt = σs + σa,  α = σs / σt
//   ∂σt/∂x = ∂σs/∂x + ∂σa/∂x,  ∂α/∂x = (σa ∂σs/∂x − σs ∂σa/∂x) / σt².
// This is exact (the chain rule) and avoids re-evaluating the QD model once per 4 parameters, as a
// DynamicAutoDiffCostFunction would.
#pragma once

#include <ceres/ceres.h>

#include <atomic>
#include <vector>

#include "appfab/core/parallel.h"
#include "appfab/fit/forward.h"

namespace appfab::fit {

inline constexpr double kMixAlbedoMax = 1.0 - 1e-9;

// Residuals (scaled) and their derivatives with respect to α and σt (skipped, and evaluated in plain
// doubles, when both derivative outputs are null). False when (α, σt) is not physical.
inline bool residuals_and_partials(const ForwardModel& model, const BandTarget& target, double albedo,
                                   double sigma_t, double scale, double* residuals, double* d_albedo,
                                   double* d_sigma_t) {
  if (!(sigma_t > 0) || !(albedo > 0) || !std::isfinite(albedo) || !std::isfinite(sigma_t)) return false;
  bool clamped = false;
  if (albedo > kMixAlbedoMax) albedo = kMixAlbedoMax, clamped = true;
  if (!d_albedo && !d_sigma_t) {  // residuals only (Ceres' trial steps): no Jets
    appearance_residuals(model, target, albedo, sigma_t, residuals);
    for (int i = 0; i < target.num_residuals(); ++i) residuals[i] *= scale;
    return true;
  }
  using J = ceres::Jet<double, 2>;
  const int n = target.num_residuals();
  std::vector<J> r(n);
  appearance_residuals(model, target, J(albedo, 0), J(sigma_t, 1), r.data());
  for (int i = 0; i < n; ++i) {
    residuals[i] = scale * r[i].a;
    if (d_albedo) d_albedo[i] = clamped ? 0.0 : scale * r[i].v[0];
    if (d_sigma_t) d_sigma_t[i] = scale * r[i].v[1];
  }
  return true;
}

// All samples of one band in one residual block: parameter block k = {σs, σa} of the k-th component
// present, conc[m][k] its concentration in sample m (0 where absent). The samples are evaluated in
// parallel (parallel_for, appfab/core/parallel.h), each writing only its own residual rows, so one evaluation
// is the same whatever the thread count (Ceres sees a single block and sums its cost in one order).
class BandCost : public ceres::CostFunction {
 public:
  struct Sample {
    const BandTarget* target;
    std::vector<double> conc;  // per present component
    double scale;              // √weight
  };
  BandCost(const ForwardModel* model, std::vector<Sample> samples, std::size_t components, int threads)
      : model_(model), samples_(std::move(samples)), components_(components), threads_(threads) {
    int rows = 0;
    for (const auto& s : samples_) offset_.push_back(rows), rows += s.target->num_residuals();
    set_num_residuals(rows);
    for (std::size_t k = 0; k < components_; ++k) mutable_parameter_block_sizes()->push_back(2);
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    std::atomic<bool> ok{true};
    parallel_for(samples_.size(), threads_, [&](std::size_t m) {
      const Sample& s = samples_[m];
      const int n = s.target->num_residuals(), row0 = offset_[m];
      double ss = 0, sa = 0;
      for (std::size_t k = 0; k < components_; ++k)
        ss += s.conc[k] * params[k][0], sa += s.conc[k] * params[k][1];
      const double st = ss + sa;
      std::vector<double> da(jacobians ? n : 0), dt(jacobians ? n : 0);
      if (!(ss > 0) || !(st > 0) ||
          !residuals_and_partials(*model_, *s.target, ss / st, st, s.scale, residuals + row0,
                                  jacobians ? da.data() : nullptr, jacobians ? dt.data() : nullptr)) {
        ok = false;
        return;
      }
      if (!jacobians) return;
      const double st2 = st * st;
      for (std::size_t k = 0; k < components_; ++k) {
        if (!jacobians[k]) continue;
        const double c = s.conc[k];
        const double dalpha_ds = c * sa / st2, dalpha_da = -c * ss / st2;  // ∂α/∂σs_k, ∂α/∂σa_k
        for (int i = 0; i < n; ++i) {
          jacobians[k][2 * (row0 + i)] = da[i] * dalpha_ds + dt[i] * c;
          jacobians[k][2 * (row0 + i) + 1] = da[i] * dalpha_da + dt[i] * c;
        }
      }
    });
    return ok;
  }

 private:
  const ForwardModel* model_;
  std::vector<Sample> samples_;
  std::vector<int> offset_;
  std::size_t components_;
  int threads_;
};

// A recipe over all bands in one residual block: one parameter block of pigment concentrations x
// (base = 1 − Σ x); in band b, σs = s0_b + Σ x_k u_bk, σa = a0_b + Σ x_k v_bk with u, v the
// pigment-minus-base differences. Bands are evaluated in parallel, each writing its own rows.
class RecipeCost : public ceres::CostFunction {
 public:
  struct Band {
    const BandTarget* target;
    double s0, a0;
    std::vector<double> u, v;
  };
  RecipeCost(const ForwardModel* model, std::vector<Band> bands, int threads)
      : model_(model), bands_(std::move(bands)), threads_(threads) {
    int rows = 0;
    for (const auto& b : bands_) offset_.push_back(rows), rows += b.target->num_residuals();
    set_num_residuals(rows);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(bands_.front().u.size()));
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const double* x = params[0];
    std::atomic<bool> ok{true};
    parallel_for(bands_.size(), threads_, [&](std::size_t b) {
      const Band& l = bands_[b];
      const std::size_t m = l.u.size();
      double ss = l.s0, sa = l.a0;
      for (std::size_t k = 0; k < m; ++k) ss += x[k] * l.u[k], sa += x[k] * l.v[k];
      const double st = ss + sa;
      const int n = l.target->num_residuals(), row0 = offset_[b];
      const bool want = jacobians && jacobians[0];
      std::vector<double> da(want ? n : 0), dt(want ? n : 0);
      if (!(ss > 0) || !(sa > 0) ||
          !residuals_and_partials(*model_, *l.target, ss / st, st, 1.0, residuals + row0,
                                  want ? da.data() : nullptr, want ? dt.data() : nullptr)) {
        ok = false;
        return;
      }
      if (!jacobians || !jacobians[0]) return;
      const double st2 = st * st;
      for (std::size_t k = 0; k < m; ++k) {
        const double dalpha = (sa * l.u[k] - ss * l.v[k]) / st2, dsigma_t = l.u[k] + l.v[k];
        for (int i = 0; i < n; ++i) jacobians[0][(row0 + i) * m + k] = da[i] * dalpha + dt[i] * dsigma_t;
      }
    });
    return ok;
  }

 private:
  const ForwardModel* model_;
  std::vector<Band> bands_;
  std::vector<int> offset_;
  int threads_;
};

}  // namespace appfab::fit
