// Mixture optimisation (spec §3.5.4, eq. 3.14) and the local method (§3.6, eq. 3.15–3.17).
#include "appfab/fit/mixture.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "appfab/core/bands.h"
#include "appfab/core/progress.h"
#include "mix_cost.h"

namespace appfab::fit {
namespace {

// Pigment indices (components order without the base).
std::vector<int> pigment_indices(const PigmentSet& s) {
  std::vector<int> idx;
  const int base = s.base_index();
  for (std::size_t p = 0; p < s.components.size(); ++p)
    if (static_cast<int>(p) != base) idx.push_back(static_cast<int>(p));
  return idx;
}

// σs, σa of the mix as base + Σ_k c_k (σ_k − σ_base) (eq. 3.14 with c_base = 1 − Σ c_k).
struct BandLinear {
  double base_s = 0, base_a = 0;
  std::vector<double> ds, da;
};
BandLinear band_linear(const PigmentSet& s, std::size_t b) {
  BandLinear l;
  const int base = s.base_index();
  l.base_s = s.sigma_s_per_mm[base][b];
  l.base_a = s.sigma_a_per_mm[base][b];
  for (int p : pigment_indices(s)) {
    l.ds.push_back(s.sigma_s_per_mm[p][b] - l.base_s);
    l.da.push_back(s.sigma_a_per_mm[p][b] - l.base_a);
  }
  return l;
}

struct LinearCost {
  std::vector<BandLinear> lin;
  std::vector<double> target_s, target_t;
  template <typename T>
  bool operator()(T const* const* params, T* residuals) const {
    const T* c = params[0];
    for (std::size_t b = 0; b < lin.size(); ++b) {
      T ss(lin[b].base_s), sa(lin[b].base_a);
      for (std::size_t k = 0; k < lin[b].ds.size(); ++k) ss += c[k] * lin[b].ds[k], sa += c[k] * lin[b].da[k];
      residuals[2 * b] = (ss - target_s[b]) / std::max(target_s[b], 1e-9);
      residuals[2 * b + 1] = (ss + sa - target_t[b]) / std::max(target_t[b], 1e-9);
    }
    return true;
  }
};

// Where the pigment set meets the target: the same bands, at the same centres.
void check_bands(const PigmentSet& s, const std::vector<BandTarget>& targets) {
  std::vector<double> centres;
  for (const auto& t : targets) centres.push_back(t.centre_nm);
  check_band_centres(s.band_centres_nm, "the pigment set", centres, "the target measurement");
}

ceres::Solver::Options solver_options(int max_iterations) {
  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.num_threads = 1;  // RecipeCost evaluates the bands on MixtureOptions::threads threads
  return so;
}

std::vector<double> full_vector(const PigmentSet& s, const std::vector<double>& pig) {
  std::vector<double> c(s.components.size(), 0.0);
  const auto idx = pigment_indices(s);
  double sum = 0;
  for (std::size_t k = 0; k < idx.size(); ++k) c[idx[k]] = pig[k], sum += pig[k];
  c[s.base_index()] = 1.0 - sum;
  return c;
}

}  // namespace

void MixtureOptions::validate() const {
  require(max_fraction > 0 && max_fraction <= 1, "max_fraction", max_fraction, "must be in (0, 1]");
  require(max_iterations >= 1, "max_iterations", max_iterations, "must be >= 1");
  require(threads >= 1 && threads <= 256, "threads", threads, "must be in [1, 256]");
}

void LocalOptions::validate() const {
  require(std::isfinite(k_reg) && k_reg >= 0, "k_reg", k_reg, "must be >= 0");
  require(max_iterations >= 1 && max_iterations <= 50, "max_iterations", max_iterations,
          "must be in [1, 50]");
  require(tolerance >= 0, "tolerance", tolerance, "must be >= 0");
  pigment_fit.validate();
  mixture.validate();
}

std::vector<BandTarget> band_targets(const Measurement& target, const MaterialFit& fit) {
  std::vector<BandTarget> t;
  for (std::size_t b = 0; b < target.bands.size(); ++b)
    t.push_back(make_band_target(target, b, fit.bands[b].range_mm, "'" + target.sample + "'"));
  return t;
}

MixtureResult evaluate_mixture(const ForwardModel& model, const PigmentSet& s,
                               const std::vector<BandTarget>& targets, const std::vector<double>& c) {
  check_bands(s, targets);
  MixtureResult r;
  r.c = c;
  const int base = s.base_index();
  for (std::size_t p = 0; p < s.components.size(); ++p)
    if (static_cast<int>(p) != base) r.recipe[s.components[p]] = c[p];
  for (std::size_t b = 0; b < targets.size(); ++b) {
    const MixedParameters mp = s.mix(c, b);
    const Distance d = appearance_distance(model, targets[b], mp.albedo(), mp.sigma_t_per_mm());
    r.bands.push_back(d);
    r.total.total += d.total, r.total.rho += d.rho, r.total.shape += d.shape;
  }
  return r;
}

MixtureResult linear_mixture(const ForwardModel& model, const PigmentSet& s, const MaterialFit& fit,
                             const std::vector<BandTarget>& targets, const MixtureOptions& o) {
  model.validate();
  o.validate();
  s.validate();
  model.validate();
  check_bands(s, targets);
  const auto idx = pigment_indices(s);
  auto* functor = new LinearCost;
  for (std::size_t b = 0; b < s.num_bands(); ++b) {
    functor->lin.push_back(band_linear(s, b));
    functor->target_s.push_back(fit.bands[b].sigma_s_per_mm());
    functor->target_t.push_back(fit.bands[b].sigma_t_per_mm);
  }
  std::vector<double> c(idx.size(), 0.0);
  // Start at a small equal share, inside the bounds.
  for (auto& v : c) v = 1e-3 * o.max_fraction;
  auto* cost = new ceres::DynamicAutoDiffCostFunction<LinearCost, 8>(functor);
  cost->AddParameterBlock(static_cast<int>(idx.size()));
  cost->SetNumResiduals(static_cast<int>(2 * s.num_bands()));
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, c.data());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    problem.SetParameterLowerBound(c.data(), static_cast<int>(k), 0.0);
    problem.SetParameterUpperBound(c.data(), static_cast<int>(k), o.max_fraction);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(o.max_iterations), &problem, &summary);
  if (!summary.IsSolutionUsable()) throw Error(ErrorCode::kNumerical, "linear mixture: " + summary.message);
  MixtureResult r = evaluate_mixture(model, s, targets, full_vector(s, c));
  r.iterations = static_cast<int>(summary.iterations.size());
  r.termination = summary.message;
  return r;
}

MixtureResult optimise_mixture(const ForwardModel& model, const PigmentSet& s,
                               const std::vector<BandTarget>& targets, const std::vector<double>& start,
                               const MixtureOptions& o) {
  model.validate();
  o.validate();
  s.validate();
  model.validate();
  check_bands(s, targets);
  require(start.size() == s.components.size(),
          "optimise_mixture: start vector length differs from components");
  const auto idx = pigment_indices(s);
  std::vector<double> c;
  for (int p : idx) c.push_back(std::clamp(start[p], 0.0, o.max_fraction));
  ceres::Problem problem;
  std::vector<RecipeCost::Band> bands;
  for (std::size_t b = 0; b < targets.size(); ++b) {
    const BandLinear lin = band_linear(s, b);
    bands.push_back({&targets[b], lin.base_s, lin.base_a, lin.ds, lin.da});
  }
  problem.AddResidualBlock(new RecipeCost(&model, std::move(bands), o.threads), nullptr, c.data());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    problem.SetParameterLowerBound(c.data(), static_cast<int>(k), 0.0);
    problem.SetParameterUpperBound(c.data(), static_cast<int>(k), o.max_fraction);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(o.max_iterations), &problem, &summary);
  if (!summary.IsSolutionUsable())
    throw Error(ErrorCode::kNumerical, "mixture optimisation: " + summary.message);
  MixtureResult r = evaluate_mixture(model, s, targets, full_vector(s, c));
  r.iterations = static_cast<int>(summary.iterations.size());
  r.termination = summary.message;
  return r;
}

std::vector<BandPrediction> predict(const ForwardModel& model, const PigmentSet& s,
                                    const std::vector<double>& c, double thickness_mm,
                                    const std::vector<double>& r_mm) {
  model.validate();
  std::vector<BandPrediction> out;
  for (std::size_t b = 0; b < s.num_bands(); ++b) {
    const MixedParameters mp = s.mix(c, b);
    BandPrediction p;
    p.centre_nm = s.band_centres_nm[b];
    p.sigma_s_per_mm = mp.sigma_s_per_mm;
    p.sigma_a_per_mm = mp.sigma_a_per_mm;
    p.sigma_t_per_mm = mp.sigma_t_per_mm();
    p.albedo = mp.albedo();
    p.rho = model.rho(p.albedo, p.sigma_t_per_mm, thickness_mm);
    p.r_mm = r_mm;
    p.profile.resize(r_mm.size());
    model.profile(p.albedo, p.sigma_t_per_mm, thickness_mm, r_mm, p.profile.data());
    out.push_back(std::move(p));
  }
  return out;
}

Measurement predicted_measurement(const std::vector<BandPrediction>& bands, const std::string& sample,
                                  double thickness_mm, double eta, double relative_sigma, double rho_sigma) {
  Measurement m;
  m.sample = sample;
  m.thickness_mm = thickness_mm;
  m.eta = eta;
  for (const auto& b : bands) {
    BandMeasurement bm;
    bm.centre_nm = b.centre_nm;
    bm.rho = b.rho;
    bm.rho_sigma = rho_sigma;
    bm.r_mm = b.r_mm;
    bm.profile = b.profile;
    for (double v : b.profile) bm.profile_sigma.push_back(relative_sigma * std::abs(v));
    m.bands.push_back(std::move(bm));
  }
  return m;
}

double mixture_similarity(const PigmentSet& s, const std::vector<double>& c1, const std::vector<double>& c2) {
  const int base = s.base_index();
  double n1 = 0, n2 = 0, dot = 0;
  for (std::size_t p = 0; p < s.components.size(); ++p) {
    if (static_cast<int>(p) == base) continue;
    n1 += c1[p] * c1[p];
    n2 += c2[p] * c2[p];
    dot += c1[p] * c2[p];
  }
  if (n1 <= 0 || n2 <= 0) return 0.0;
  return dot / std::sqrt(n1 * n2);  // eq. 3.17
}

std::vector<std::vector<double>> local_weights(const PigmentSet& s, const PreparedDatabase& db,
                                               const std::vector<double>& c) {
  const std::size_t nb = db.band_centres_nm.size();
  std::vector<std::vector<double>> w(db.num_samples(), std::vector<double>(nb, 0.0));
  for (std::size_t b = 0; b < nb; ++b) {
    double wmax = 0;
    for (std::size_t m = 0; m < db.num_samples(); ++m) {
      w[m][b] = db.z[m][b] * mixture_similarity(s, c, db.c[m]);  // eq. 3.16
      wmax = std::max(wmax, w[m][b]);
    }
    if (wmax > 0)
      for (auto& row : w) row[b] /= wmax;  // unit maximum, the scale k_reg is relative to
  }
  return w;
}

LocalResult local_recipe(const ForwardModel& model, const PreparedDatabase& db, const PigmentSet& global,
                         const std::vector<BandTarget>& targets, const MixtureResult& global_recipe,
                         const LocalOptions& o) {
  o.validate();
  check_band_centres(global.band_centres_nm, "the pigment set", db.band_centres_nm, "the database");
  check_bands(global, targets);
  LocalResult r;
  r.mixture = global_recipe;
  r.pigments = global;
  std::vector<double> c = global_recipe.c;
  // Every candidate recipe (the global one, then each round's) is scored by what the local model
  // around it predicts, F(c; Σ_local(c)) summed over bands: the local Σ fitted with the weights of c
  // itself is the model that knows c's neighbourhood best. A round is accepted only when its
  // candidate scores below every earlier one; otherwise the best so far is kept (§3.6's rounds may
  // wander when the neighbours disagree with the target).
  double best_score = std::numeric_limits<double>::infinity();
  auto consider = [&](const PigmentSet& local, const std::vector<double>& candidate, int round) {
    MixtureResult scored = evaluate_mixture(model, local, targets, candidate);
    r.score_per_round.push_back(scored.total.total);
    if (scored.total.total < best_score) {
      best_score = scored.total.total;
      r.accepted_round = round;
      r.mixture = std::move(scored);
      r.pigments = local;
    }
  };
  Progress progress("local pigment rounds (§3.6)", static_cast<std::uint64_t>(o.max_iterations) + 1);
  PigmentSet local = global;
  bool converged = false;
  for (int round = 0; round < o.max_iterations; ++round) {
    const auto w = local_weights(global, db, c);
    // eq. 3.15; each round starts from the previous round's Σ (the first from the global one): the
    // weights change little between rounds, so the warm start saves most LM iterations.
    local = fit_local_pigments(model, db, local, w, o.k_reg, o.pigment_fit);
    consider(local, c, round);  // the candidate these weights centre on (round 0: the global recipe)
    MixtureResult next = optimise_mixture(model, local, targets, c, o.mixture);
    double change = 0;
    for (std::size_t p = 0; p < c.size(); ++p) change = std::max(change, std::abs(next.c[p] - c[p]));
    c = next.c;
    r.rounds = round + 1;
    r.distance_per_round.push_back(next.total.total);
    progress.advance();
    double largest = 0;
    for (const auto& [name, v] : next.recipe) largest = std::max(largest, v);
    if (change <= o.tolerance * largest) {
      // Converged: the last candidate is (to tolerance) the one just scored; score it under this Σ.
      MixtureResult scored = std::move(next);
      r.score_per_round.push_back(scored.total.total);
      if (scored.total.total < best_score) {
        best_score = scored.total.total;
        r.accepted_round = round + 1;
        r.mixture = std::move(scored);
        r.pigments = local;
      }
      converged = true;
      break;
    }
  }
  if (!converged) {
    // The last round's candidate under the local model around it (one more eq. 3.15 fit).
    local = fit_local_pigments(model, db, local, local_weights(global, db, c), o.k_reg, o.pigment_fit);
    consider(local, c, r.rounds);
  }
  progress.finish();
  return r;
}

}  // namespace appfab::fit
