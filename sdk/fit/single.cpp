// Single-material fit, spec §3.5.2 (eq. 3.7–3.10).
#include "appfab/fit/single.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "appfab/core/parallel.h"

namespace appfab::fit {
namespace {

constexpr double kAlbedoMin = 1e-6, kAlbedoMax = 1.0 - 1e-9;
constexpr double kSigmaTMin = 1e-6, kSigmaTMax = 1e6;

struct SingleCost {
  const ForwardModel* model;
  const BandTarget* target;
  template <typename T>
  bool operator()(const T* x, T* residuals) const {
    appearance_residuals(*model, *target, x[0], x[1], residuals);
    return true;
  }
};

// The 1σ of (α, σt) that the measurement's noise (profile_sigma, rho_sigma) leaves in the fit,
// linearised at the optimum: the least-squares estimator's covariance (JᵀJ)⁻¹ Jᵀ S J (JᵀJ)⁻¹ with
// S the residuals' noise variances (the fit is not noise-weighted, hence the sandwich).
void parameter_sigmas(const ForwardModel& model, const BandTarget& target, const double* x, BandFit& f) {
  const int nr = target.num_residuals();
  ceres::AutoDiffCostFunction<SingleCost, ceres::DYNAMIC, 2> cost(new SingleCost{&model, &target}, nr);
  std::vector<double> res(nr), jac(2 * static_cast<std::size_t>(nr));
  const double* params[] = {x};
  double* jacobians[] = {jac.data()};
  const double inf = std::numeric_limits<double>::infinity();
  f.albedo_sigma = f.sigma_t_sigma_per_mm = inf;
  if (!cost.Evaluate(params, res.data(), jacobians)) return;
  double a00 = 0, a01 = 0, a11 = 0, b00 = 0, b01 = 0, b11 = 0;
  for (int i = 0; i < nr; ++i) {
    const double j0 = jac[2 * i], j1 = jac[2 * i + 1];
    const double s = i + 1 < nr ? std::sqrt(target.weight[i]) * target.target_cbrt_sigma[i]
                                : std::sqrt(model.rho_weight) * target.rho_sigma;
    a00 += j0 * j0, a01 += j0 * j1, a11 += j1 * j1;
    b00 += s * s * j0 * j0, b01 += s * s * j0 * j1, b11 += s * s * j1 * j1;
  }
  const double det = a00 * a11 - a01 * a01;
  if (!(det > 0) || !std::isfinite(det)) return;
  const double i00 = a11 / det, i01 = -a01 / det, i11 = a00 / det;        // (JᵀJ)⁻¹
  const double t00 = i00 * b00 + i01 * b01, t01 = i00 * b01 + i01 * b11;  // I B
  const double t10 = i01 * b00 + i11 * b01, t11 = i01 * b01 + i11 * b11;
  const double c00 = t00 * i00 + t01 * i01, c11 = t10 * i01 + t11 * i11;  // (I B) I
  if (c00 >= 0) f.albedo_sigma = std::sqrt(c00);
  if (c11 >= 0) f.sigma_t_sigma_per_mm = std::sqrt(c11);
}

}  // namespace

void SingleFitOptions::validate() const {
  range.validate();
  require(init_iterations >= 1 && init_iterations <= 50, "init_iterations", init_iterations,
          "must be in [1, 50]");
  require(max_iterations >= 1, "max_iterations", max_iterations, "must be >= 1");
  require(threads >= 1 && threads <= 256, "threads", threads, "must be in [1, 256]");
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  require(x.size() == y.size() && x.size() >= 2, "fit_line: needs >= 2 points with x and y of one length");
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sx += x[i], sy += y[i];
  const double mx = sx / n, my = sy / n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    sxx += (x[i] - mx) * (x[i] - mx), sxy += (x[i] - mx) * (y[i] - my);
  require(sxx > 0, "fit_line: all x are equal");
  LineFit f;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  double ss = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double e = y[i] - (f.intercept + f.slope * x[i]);
    ss += e * e;
  }
  f.rms = std::sqrt(ss / n);
  return f;
}

std::array<double, 2> find_fit_range(const BandMeasurement& band, const FitRangeOptions& o, bool* found) {
  o.validate();
  if (found) *found = true;
  if (band.fit_range_mm) return *band.fit_range_mm;
  const optics::FitRange r = optics::find_fit_range(band.r_mm, band.profile, band.profile_sigma, o);
  if (r.samples == 0) {
    std::ostringstream why;
    why << "band " << band.centre_nm << " nm: " << r.source;
    throw Error(ErrorCode::kInvalidArgument, why.str());
  }
  if (found) *found = r.found;
  return r.range_mm;
}

std::array<double, 2> initial_guess(const ForwardModel& model, const Measurement& m, std::size_t band,
                                    std::array<double, 2> range_mm, int iterations) {
  const BandMeasurement& b = m.bands[band];
  std::vector<double> x, y;
  for (std::size_t i = 0; i < b.r_mm.size(); ++i)
    if (b.r_mm[i] >= range_mm[0] && b.r_mm[i] <= range_mm[1] && b.profile[i] > 0 && b.r_mm[i] > 0) {
      x.push_back(b.r_mm[i]);
      y.push_back(std::log(b.r_mm[i] * b.profile[i]));
    }
  const double slope = std::abs(fit_line(x, y).slope);  // √(σa/D), eq. 3.8
  const double inf = std::numeric_limits<double>::infinity();
  // ρ̄ clamped into what the table reaches at this optical thickness (noise can push it outside).
  auto invert = [&](double tau) {
    const double lo = model.rho_table->rho(0.0, tau), hi = model.rho_table->rho(1.0 - 1e-6, tau);
    return model.rho_table->albedo_from_rho(std::clamp(b.rho, lo + 1e-12 * (hi - lo), hi - 1e-9 * (hi - lo)),
                                            tau);
  };
  double albedo = invert(inf);  // first round: d = ∞
  double sigma_t = 1.0;
  for (int it = 0; it < iterations; ++it) {
    albedo = std::clamp(albedo, kAlbedoMin, 1.0 - 1e-7);
    // Grosjean D = (2σa + σs)/(3σt²) (the QD model's) gives σa/D = 3(1−α)σt²/(2−α).
    sigma_t = std::clamp(slope * std::sqrt((2.0 - albedo) / (3.0 * (1.0 - albedo))), kSigmaTMin, kSigmaTMax);
    if (it + 1 < iterations) albedo = invert(sigma_t * m.thickness_mm);
  }
  return {albedo, sigma_t};
}

MaterialFit fit_material(const ForwardModel& model, const Measurement& m, const SingleFitOptions& o) {
  model.validate();
  o.validate();
  m.validate();
  model.validate();
  model.check_measurement(m, "'" + m.sample + "'");  // ρ and the profile at the sample's own eta
  MaterialFit out;
  out.sample = m.sample;
  out.thickness_mm = m.thickness_mm;
  out.bands.resize(m.bands.size());
  parallel_for(m.bands.size(), o.threads, [&](std::size_t b) {  // bands are independent
    BandFit f;
    f.centre_nm = m.bands[b].centre_nm;
    f.range_mm = find_fit_range(m.bands[b], o.range, &f.range_found);
    const BandTarget target = make_band_target(m, b, f.range_mm, "'" + m.sample + "'");
    const auto x0 = initial_guess(model, m, b, f.range_mm, o.init_iterations);
    f.initial_albedo = x0[0];
    f.initial_sigma_t_per_mm = x0[1];
    double x[2] = {x0[0], x0[1]};
    if (o.optimise) {
      ceres::Problem problem;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SingleCost, ceres::DYNAMIC, 2>(
                                   new SingleCost{&model, &target}, target.num_residuals()),
                               nullptr, x);
      problem.SetParameterLowerBound(x, 0, kAlbedoMin);
      problem.SetParameterUpperBound(x, 0, kAlbedoMax);
      problem.SetParameterLowerBound(x, 1, kSigmaTMin);
      problem.SetParameterUpperBound(x, 1, kSigmaTMax);
      ceres::Solver::Options so;
      so.minimizer_type = ceres::TRUST_REGION;
      so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
      so.linear_solver_type = ceres::DENSE_QR;
      so.max_num_iterations = o.max_iterations;
      so.function_tolerance = 1e-12;
      so.parameter_tolerance = 1e-12;
      so.num_threads = 1;
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      if (!summary.IsSolutionUsable())
        throw Error(ErrorCode::kNumerical, "'" + m.sample + "' band " + std::to_string(b) +
                                               ": Levenberg-Marquardt failed: " + summary.message);
      f.iterations = static_cast<int>(summary.iterations.size());
      f.termination = summary.message;
    } else {
      f.termination = "initial guess only";
    }
    f.albedo = x[0];
    f.sigma_t_per_mm = x[1];
    parameter_sigmas(model, target, x, f);
    f.residual = appearance_distance(model, target, x[0], x[1]);
    out.bands[b] = f;
  });
  return out;
}

std::vector<double> confidence(const std::vector<double>& d) {
  require(!d.empty(), "confidence: no residuals");
  std::vector<double> s = d;
  std::sort(s.begin(), s.end());
  auto quantile = [&](double q) {  // linear interpolation between order statistics
    const double pos = q * static_cast<double>(s.size() - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(pos));
    const std::size_t j = std::min(i + 1, s.size() - 1);
    return s[i] + (pos - static_cast<double>(i)) * (s[j] - s[i]);
  };
  const double median = quantile(0.5), p75 = quantile(0.75);
  std::vector<double> z(d.size());
  for (std::size_t m = 0; m < d.size(); ++m) {
    const double den = d[m] - p75 + median;  // eq. 3.10
    z[m] = den > 0 ? std::min(median / den, 1.0) : 1.0;
  }
  return z;
}

}  // namespace appfab::fit
