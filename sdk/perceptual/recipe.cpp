// Perceptual recipes: eq. 3.18, the argmin of F̃ over the pigment concentrations (spec §3.10).
#include "appfab/perceptual/recipe.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>

#include "appfab/core/bands.h"
#include "appfab/core/error.h"

namespace appfab::perceptual {
namespace {

std::vector<int> pigment_indices(const fit::PigmentSet& s) {
  std::vector<int> idx;
  const int base = s.base_index();
  for (std::size_t p = 0; p < s.components.size(); ++p)
    if (static_cast<int>(p) != base) idx.push_back(static_cast<int>(p));
  return idx;
}

std::vector<double> full_vector(const fit::PigmentSet& s, const std::vector<int>& idx, const double* x) {
  std::vector<double> c(s.components.size(), 0.0);
  double sum = 0;
  for (std::size_t k = 0; k < idx.size(); ++k) c[idx[k]] = std::max(x[k], 0.0), sum += c[idx[k]];
  c[s.base_index()] = 1.0 - sum;
  return c;
}

// F̃'s residuals over the pigment fractions x (base = 1 − Σ x), under the linear mixing of eq. 3.13:
// in band b, σs = s0 + Σ x_k u_k, σa = a0 + Σ x_k v_k (pigment minus base). The residuals' partials in
// (α, σt) per band (perceptual_residuals) are chained to x as in fit/mix_cost.h:
//   ∂σt/∂x_k = u_k + v_k,  ∂α/∂x_k = (σa u_k − σs v_k) / σt².
class PerceptualCost : public ceres::CostFunction {
 public:
  PerceptualCost(const fit::ForwardModel* model, const fit::PigmentSet* s, const PerceptualTarget* t,
                 const ColourSpace* colour, const PerceptualOptions* o, const std::vector<int>& idx)
      : model_(model), target_(t), colour_(colour), options_(o) {
    const int base = s->base_index();
    for (std::size_t b = 0; b < s->num_bands(); ++b) {
      Band l;
      l.s0 = s->sigma_s_per_mm[base][b];
      l.a0 = s->sigma_a_per_mm[base][b];
      for (int p : idx) {
        l.u.push_back(s->sigma_s_per_mm[p][b] - l.s0);
        l.v.push_back(s->sigma_a_per_mm[p][b] - l.a0);
      }
      bands_.push_back(std::move(l));
    }
    set_num_residuals(static_cast<int>(t->r_mm.size() + 1));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(idx.size()));
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const double* x = params[0];
    const std::size_t nb = bands_.size(), m = bands_.front().u.size(), rows = target_->r_mm.size() + 1;
    std::vector<double> ss(nb), sa(nb), albedo(nb), sigma_t(nb);
    for (std::size_t b = 0; b < nb; ++b) {
      ss[b] = bands_[b].s0, sa[b] = bands_[b].a0;
      for (std::size_t k = 0; k < m; ++k) ss[b] += x[k] * bands_[b].u[k], sa[b] += x[k] * bands_[b].v[k];
      if (!(ss[b] > 0) || !(sa[b] > 0) || !std::isfinite(ss[b] + sa[b])) return false;  // not physical
      sigma_t[b] = ss[b] + sa[b];
      albedo[b] = ss[b] / sigma_t[b];
    }
    const bool want = jacobians != nullptr && jacobians[0] != nullptr;
    std::vector<double> da(want ? rows * nb : 0), dt(want ? rows * nb : 0);
    perceptual_residuals(*model_, *target_, *colour_, *options_, albedo, sigma_t, residuals,
                         want ? da.data() : nullptr, want ? dt.data() : nullptr);
    for (std::size_t i = 0; i < rows; ++i)
      if (!std::isfinite(residuals[i])) return false;
    if (!want) return true;
    for (std::size_t i = 0; i < rows; ++i)
      for (std::size_t k = 0; k < m; ++k) {
        double d = 0;
        for (std::size_t b = 0; b < nb; ++b) {
          const double st2 = sigma_t[b] * sigma_t[b];
          const double dalpha = (sa[b] * bands_[b].u[k] - ss[b] * bands_[b].v[k]) / st2;
          d += da[i * nb + b] * dalpha + dt[i * nb + b] * (bands_[b].u[k] + bands_[b].v[k]);
        }
        jacobians[0][i * m + k] = d;
      }
    return true;
  }

 private:
  struct Band {
    double s0 = 0, a0 = 0;
    std::vector<double> u, v;
  };
  const fit::ForwardModel* model_;
  const PerceptualTarget* target_;
  const ColourSpace* colour_;
  const PerceptualOptions* options_;
  std::vector<Band> bands_;
};

}  // namespace

PerceptualRecipe optimise_perceptual(const fit::ForwardModel& model, const fit::PigmentSet& s,
                                     const PerceptualTarget& target, const ColourSpace& colour,
                                     const std::vector<fit::BandTarget>& band_targets,
                                     const std::vector<double>& start, const fit::MixtureOptions& mixture,
                                     const PerceptualOptions& o) {
  model.validate();
  mixture.validate();
  o.validate();
  s.validate();
  require(static_cast<bool>(colour.to_lab) && static_cast<bool>(colour.delta_e),
          "optimise_perceptual: the colour space is not set");
  check_band_centres(s.band_centres_nm, "the pigment set", target.band_centres_nm, "the perceptual target");
  require(start.size() == s.components.size(),
          "optimise_perceptual: start vector length differs from components");
  const auto idx = pigment_indices(s);
  std::vector<double> x;
  for (int p : idx) x.push_back(std::clamp(start[p], 0.0, mixture.max_fraction));

  PerceptualRecipe r;
  r.start_distance = perceptual_distance(model, target, colour, o, s, full_vector(s, idx, x.data()));
  ceres::Problem problem;
  problem.AddResidualBlock(new PerceptualCost(&model, &s, &target, &colour, &o, idx), nullptr, x.data());
  for (std::size_t k = 0; k < x.size(); ++k) {
    problem.SetParameterLowerBound(x.data(), static_cast<int>(k), 0.0);
    problem.SetParameterUpperBound(x.data(), static_cast<int>(k), mixture.max_fraction);
  }
  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-10;
  so.gradient_tolerance = 1e-12;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable())
    throw Error(ErrorCode::kNumerical, "perceptual recipe: " + summary.message);

  r.c = full_vector(s, idx, x.data());
  for (std::size_t k = 0; k < idx.size(); ++k) r.recipe[s.components[idx[k]]] = r.c[idx[k]];
  r.distance = perceptual_distance(model, target, colour, o, s, r.c);
  const fit::MixtureResult f = fit::evaluate_mixture(model, s, band_targets, r.c);
  r.appearance = f.total;
  r.bands = f.bands;
  r.iterations = static_cast<int>(summary.iterations.size());
  r.termination = summary.message;
  return r;
}

}  // namespace appfab::perceptual
