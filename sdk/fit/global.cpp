// Global and local pigment parameter estimation, spec §3.5.3 (eq. 3.11–3.13) and §3.6 (eq. 3.15).
#include "appfab/fit/global.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

#include "appfab/core/bands.h"
#include "appfab/core/parallel.h"
#include "appfab/core/progress.h"
#include "mix_cost.h"

namespace appfab::fit {
namespace {

using Params = std::vector<std::array<double, 2>>;  // [p] = {σs, σa} of one band

// Linear least squares for the free components' σs, σa against the single-material fits of
// `samples` (the spec's "line fit" initialisation of each stage), fixed components subtracted.
void linear_init(const PreparedDatabase& db, std::size_t band, const std::vector<std::size_t>& samples,
                 const std::vector<int>& free, Params& x) {
  if (samples.empty() || free.empty()) return;
  const Eigen::Index rows = static_cast<Eigen::Index>(samples.size());
  const Eigen::Index cols = static_cast<Eigen::Index>(free.size());
  Eigen::MatrixXd a(rows, cols);
  Eigen::MatrixXd y(rows, 2);
  std::vector<bool> is_free(db.components.size(), false);
  for (int p : free) is_free[p] = true;
  for (Eigen::Index r = 0; r < rows; ++r) {
    const std::size_t m = samples[r];
    const BandFit& f = db.singles[m].bands[band];
    double fixed_s = 0, fixed_a = 0;
    for (std::size_t p = 0; p < db.components.size(); ++p)
      if (!is_free[p]) fixed_s += db.c[m][p] * x[p][0], fixed_a += db.c[m][p] * x[p][1];
    y(r, 0) = f.sigma_s_per_mm() - fixed_s;
    y(r, 1) = f.sigma_a_per_mm() - fixed_a;
    for (Eigen::Index k = 0; k < cols; ++k) a(r, k) = db.c[m][free[k]];
  }
  const Eigen::MatrixXd sol = a.completeOrthogonalDecomposition().solve(y);
  for (Eigen::Index k = 0; k < cols; ++k) {
    x[free[k]][0] = std::max(0.0, sol(k, 0));
    x[free[k]][1] = std::max(0.0, sol(k, 1));
  }
}

// The scattering prior of PigmentFitOptions::scattering_prior: residual sqrt(λ) c_max σs_p / σ̄s, the
// fraction of a sample's scattering that pigment p adds at its highest concentration in the database.
class ScatteringPrior final : public ceres::SizedCostFunction<1, 2> {
 public:
  explicit ScatteringPrior(double k) : k_(k) {}
  bool Evaluate(double const* const* x, double* residual, double** jacobian) const override {
    residual[0] = k_ * x[0][0];
    if (jacobian && jacobian[0]) {
      jacobian[0][0] = k_;
      jacobian[0][1] = 0.0;
    }
    return true;
  }

 private:
  double k_;
};

// One Ceres problem over `samples` in one band; components not in `free` stay fixed.
int solve_band(const ForwardModel& model, const PreparedDatabase& db, std::size_t band,
               const std::vector<std::size_t>& samples, const std::vector<int>& free,
               const std::vector<double>& weight, int max_iterations, int threads, Params& x,
               double scattering_prior = 0.0) {
  if (samples.empty() || free.empty()) return 0;
  std::vector<bool> is_free(db.components.size(), false);
  for (int p : free) is_free[p] = true;
  // The components present in any of the samples; one residual block for the whole band.
  std::vector<int> present;
  for (std::size_t p = 0; p < db.components.size(); ++p)
    for (std::size_t m : samples)
      if (db.c[m][p] > 0) {
        present.push_back(static_cast<int>(p));
        break;
      }
  std::vector<BandCost::Sample> rows;
  for (std::size_t m : samples) {
    BandCost::Sample s{&db.targets[m][band], {}, std::sqrt(std::max(weight[m], 0.0))};
    for (int p : present) s.conc.push_back(std::max(db.c[m][p], 0.0));
    rows.push_back(std::move(s));
  }
  std::vector<double*> blocks;
  for (int p : present) blocks.push_back(x[p].data());
  ceres::Problem problem;
  problem.AddResidualBlock(new BandCost(&model, std::move(rows), present.size(), threads), nullptr, blocks);
  bool any_free = false;
  for (int p : present) {
    if (!is_free[p]) {
      problem.SetParameterBlockConstant(x[p].data());
    } else {
      any_free = true;
      problem.SetParameterLowerBound(x[p].data(), 0, 0.0);
      problem.SetParameterLowerBound(x[p].data(), 1, 0.0);
    }
  }
  if (!any_free) return 0;
  if (scattering_prior > 0) {
    // Colour pigments only (not the base, not white): their σs is what the dilution sets barely see.
    const int white = [&] {
      for (std::size_t p = 0; p < db.components.size(); ++p)
        if (db.components[p] == "white") return static_cast<int>(p);
      return -1;
    }();
    for (int p : present) {
      if (!is_free[p] || p == white || db.components[p] == db.base) continue;
      double c_max = 0, sum_s = 0, weight_sum = 0;
      for (std::size_t m : samples)
        if (db.c[m][p] > 0) {
          c_max = std::max(c_max, db.c[m][p]);
          sum_s += db.singles[m].bands[band].sigma_s_per_mm();
          weight_sum += 1;
        }
      const double mean_s = weight_sum > 0 ? sum_s / weight_sum : 0.0;
      if (c_max > 0 && mean_s > 0)
        problem.AddResidualBlock(new ScatteringPrior(std::sqrt(scattering_prior) * c_max / mean_s), nullptr,
                                 x[p].data());
    }
  }
  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = max_iterations;
  // Relative cost change / step: the residuals are noisy measurements (MC or camera noise sets a floor
  // of E far above 1e-6 of the cost), so tighter tolerances only buy iterations.
  so.function_tolerance = 1e-6;
  so.parameter_tolerance = 1e-6;
  so.num_threads = 1;  // one block; BandCost evaluates its samples on `threads` threads
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable())
    throw Error(ErrorCode::kNumerical, "pigment fit, band " + std::to_string(band) + ": " + summary.message);
  return static_cast<int>(summary.iterations.size());
}

PigmentSet empty_set(const PreparedDatabase& db) {
  PigmentSet s;
  s.components = db.components;
  s.base = db.base;
  s.band_centres_nm = db.band_centres_nm;
  s.sigma_s_per_mm.assign(db.components.size(), std::vector<double>(db.band_centres_nm.size(), 0.0));
  s.sigma_a_per_mm = s.sigma_s_per_mm;
  return s;
}

void store_band(const Params& x, std::size_t b, PigmentSet& out) {
  for (std::size_t p = 0; p < x.size(); ++p) {
    out.sigma_s_per_mm[p][b] = x[p][0];
    out.sigma_a_per_mm[p][b] = x[p][1];
  }
}

// The database's samples were fitted at db.eta; a model of another index would mix two ρ tables.
void check_model(const ForwardModel& model, const PreparedDatabase& db) {
  model.validate();
  if (!(std::abs(model.eta - db.eta) <= 1e-9))
    throw Error(ErrorCode::kInvalidArgument,
                "pigment fit: the forward model's eta = " + std::to_string(model.eta) +
                    " differs from the database's eta = " + std::to_string(db.eta));
}

void finish_summary(const ForwardModel& model, const PreparedDatabase& db, const PigmentSet& out,
                    const std::vector<int>& iterations, std::chrono::steady_clock::time_point t0,
                    PigmentFitSummary* summary) {
  if (!summary) return;
  summary->residuals = database_residuals(model, db, out);
  summary->iterations = iterations;
  summary->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

PreparedDatabase with_sample(const ForwardModel& model, const PreparedDatabase& db, const Measurement& m,
                             const std::string& name, const std::string& dilution_set,
                             const std::vector<double>& c, const SingleFitOptions& options) {
  require(c.size() == db.components.size(), "with_sample: one concentration per component needed");
  check_band_centres(db.band_centres_nm, "the database", m.band_centres_nm(), "sample '" + name + "'");
  model.check_measurement(m, "sample '" + name + "'");
  PreparedDatabase p = db;
  MaterialFit f = fit_material(model, m, options);
  std::vector<BandTarget> t;
  for (std::size_t b = 0; b < db.band_centres_nm.size(); ++b)
    t.push_back(make_band_target(m, b, f.bands[b].range_mm, name));
  p.targets.push_back(std::move(t));
  p.singles.push_back(std::move(f));
  p.c.push_back(c);
  p.names.push_back(name);
  p.dilution_sets.push_back(dilution_set);
  const std::size_t nb = db.band_centres_nm.size();
  p.z.assign(p.num_samples(), std::vector<double>(nb, 1.0));
  for (std::size_t b = 0; b < nb; ++b) {
    std::vector<double> d;
    for (const auto& s : p.singles) d.push_back(s.bands[b].residual.total);
    const auto z = confidence(d);
    for (std::size_t k = 0; k < p.num_samples(); ++k) p.z[k][b] = z[k];
  }
  return p;
}

void PigmentFitOptions::validate() const {
  require(max_iterations >= 1, "max_iterations", max_iterations, "must be >= 1");
  require(threads >= 1 && threads <= 256, "threads", threads, "must be in [1, 256]");
  require(std::isfinite(scattering_prior) && scattering_prior >= 0 && scattering_prior <= 1e6,
          "scattering_prior", scattering_prior, "must be in [0, 1e6]");
}

PreparedDatabase prepare_database(const ForwardModel& model, const Database& db,
                                  const SingleFitOptions& options) {
  model.validate();
  db.validate();
  model.validate();
  for (const auto& s : db.samples) model.check_measurement(s.measurement, "database sample '" + s.name + "'");
  PreparedDatabase p;
  p.eta = model.eta;
  p.components = db.components;
  p.base = db.base;
  p.band_centres_nm = db.samples.front().measurement.band_centres_nm();
  p.c = db.concentration_matrix();
  for (std::size_t k = 0; k < p.components.size(); ++k) {
    bool any = false;
    for (const auto& row : p.c) any |= row[k] > 0;
    if (!any)
      throw Error(ErrorCode::kInvalidArgument,
                  "database: no sample contains component '" + p.components[k] + "', so it cannot be fitted");
  }
  const std::size_t nb = p.band_centres_nm.size();
  Progress progress("single-material fits (§3.5.2)", db.samples.size());
  const std::size_t ns = db.samples.size();
  p.targets.resize(ns);
  p.singles.resize(ns);
  SingleFitOptions one = options;
  one.threads = 1;  // samples in parallel, the bands of each in turn
  std::mutex progress_mutex;
  parallel_for(ns, options.threads, [&](std::size_t m) {
    const auto& s = db.samples[m];
    MaterialFit f = fit_material(model, s.measurement, one);
    std::vector<BandTarget> t;
    for (std::size_t b = 0; b < nb; ++b)
      t.push_back(make_band_target(s.measurement, b, f.bands[b].range_mm, s.name));
    p.targets[m] = std::move(t);
    p.singles[m] = std::move(f);
    const std::lock_guard<std::mutex> lock(progress_mutex);
    progress.advance();
  });
  progress.finish();
  for (const auto& s : db.samples) {
    p.names.push_back(s.name);
    p.dilution_sets.push_back(s.dilution_set);
  }
  p.z.assign(p.num_samples(), std::vector<double>(nb, 1.0));
  for (std::size_t b = 0; b < nb; ++b) {
    std::vector<double> d;
    for (const auto& f : p.singles) d.push_back(f.bands[b].residual.total);
    const auto z = confidence(d);
    for (std::size_t m = 0; m < p.num_samples(); ++m) p.z[m][b] = z[m];
  }
  return p;
}

std::vector<std::vector<Distance>> database_residuals(const ForwardModel& model, const PreparedDatabase& db,
                                                      const PigmentSet& pigments) {
  check_model(model, db);
  std::vector<std::vector<Distance>> out(db.num_samples());
  for (std::size_t m = 0; m < db.num_samples(); ++m)
    for (std::size_t b = 0; b < db.band_centres_nm.size(); ++b) {
      const MixedParameters mp = pigments.mix(db.c[m], b);
      out[m].push_back(appearance_distance(model, db.targets[m][b], mp.albedo(), mp.sigma_t_per_mm()));
    }
  return out;
}

PigmentSet fit_global_pigments(const ForwardModel& model, const PreparedDatabase& db,
                               const PigmentFitOptions& o, PigmentFitSummary* summary) {
  o.validate();
  check_model(model, db);
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t nb = db.band_centres_nm.size(), np = db.components.size();
  PigmentSet out = empty_set(db);
  std::vector<int> iterations(nb, 0);
  std::vector<std::size_t> all(db.num_samples());
  for (std::size_t m = 0; m < all.size(); ++m) all[m] = m;
  const int base = out.base_index();
  int white = -1;
  for (std::size_t p = 0; p < np; ++p)
    if (db.components[p] == "white") white = static_cast<int>(p);

  parallel_for(nb, o.threads, [&](std::size_t b) {
    Params x(np, {0.0, 0.0});
    std::vector<double> w(db.num_samples(), 1.0);
    if (o.use_confidence)
      for (std::size_t m = 0; m < w.size(); ++m) w[m] = db.z[m][b];
    std::vector<bool> covered(np, false);
    auto set_of = [&](const std::string& name) {
      std::vector<std::size_t> s;
      for (std::size_t m = 0; m < db.num_samples(); ++m)
        if (db.dilution_sets[m] == name) s.push_back(m);
      return s;
    };
    if (o.staged && white >= 0) {
      const auto ws = set_of("white");
      if (!ws.empty()) {  // stage 1: base + white on the white dilution set
        const std::vector<int> fr = {white, base};
        linear_init(db, b, ws, fr, x);
        iterations[b] += solve_band(model, db, b, ws, fr, w, o.max_iterations, o.threads, x);
        covered[white] = covered[base] = true;
      }
      for (std::size_t p = 0; p < np; ++p) {  // stage 2: each colour with white and base held
        if (static_cast<int>(p) == white || static_cast<int>(p) == base || !covered[base]) continue;
        const auto cs = set_of(db.components[p]);
        if (cs.empty()) continue;
        const std::vector<int> fr = {static_cast<int>(p)};
        linear_init(db, b, cs, fr, x);
        iterations[b] +=
            solve_band(model, db, b, cs, fr, w, o.max_iterations, o.threads, x, o.scattering_prior);
        covered[p] = true;
      }
    }
    std::vector<int> rest, every;
    for (std::size_t p = 0; p < np; ++p) {
      every.push_back(static_cast<int>(p));
      if (!covered[p]) rest.push_back(static_cast<int>(p));
    }
    linear_init(db, b, all, rest, x);
    if (o.joint_refine || !rest.empty())
      iterations[b] += solve_band(model, db, b, all, o.joint_refine ? every : rest, w, o.max_iterations,
                                  o.threads, x, o.scattering_prior);
    store_band(x, b, out);
  });
  finish_summary(model, db, out, iterations, t0, summary);
  return out;
}

PigmentSet fit_local_pigments(const ForwardModel& model, const PreparedDatabase& db, const PigmentSet& start,
                              const std::vector<std::vector<double>>& weights, double k_reg,
                              const PigmentFitOptions& o, PigmentFitSummary* summary) {
  o.validate();
  check_model(model, db);
  require(std::isfinite(k_reg) && k_reg >= 0, "k_reg", k_reg, "must be >= 0");
  require(weights.size() == db.num_samples(), "fit_local_pigments: one weight row per sample needed");
  require(start.components == db.components, "fit_local_pigments: start pigments do not match the database");
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t nb = db.band_centres_nm.size(), np = db.components.size();
  PigmentSet out = start;
  std::vector<int> iterations(nb, 0);
  std::vector<std::size_t> all(db.num_samples());
  for (std::size_t m = 0; m < all.size(); ++m) all[m] = m;
  std::vector<int> every;
  for (std::size_t p = 0; p < np; ++p) every.push_back(static_cast<int>(p));
  parallel_for(nb, o.threads, [&](std::size_t b) {
    Params x(np);
    for (std::size_t p = 0; p < np; ++p) x[p] = {start.sigma_s_per_mm[p][b], start.sigma_a_per_mm[p][b]};
    std::vector<double> w(db.num_samples());
    for (std::size_t m = 0; m < w.size(); ++m) w[m] = weights[m][b] + k_reg;  // eq. 3.15
    iterations[b] =
        solve_band(model, db, b, all, every, w, o.max_iterations, o.threads, x, o.scattering_prior);
    store_band(x, b, out);
  });
  finish_summary(model, db, out, iterations, t0, summary);
  return out;
}

}  // namespace appfab::fit
