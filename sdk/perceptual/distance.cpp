// The perceptual appearance distance F̃ (spec §3.10, eq. 3.19, 3.20).
#include "appfab/perceptual/distance.h"

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "appfab/core/bands.h"
#include "appfab/core/error.h"

namespace appfab::perceptual {
namespace {

constexpr double kAlbedoMax = 1.0 - 1e-9;  // as the mixture costs (fit/mix_cost.h)

void check_colour(const ColourSpace& colour) {
  require(static_cast<bool>(colour.to_lab), "ColourSpace.to_lab: not set");
  require(static_cast<bool>(colour.delta_e), "ColourSpace.delta_e: not set");
}

void check_parameters(const PerceptualTarget& t, const std::vector<double>& albedo,
                      const std::vector<double>& sigma_t) {
  if (albedo.size() != t.rho.size() || sigma_t.size() != t.rho.size()) {
    std::ostringstream os;
    os << "perceptual distance: " << albedo.size() << " albedos and " << sigma_t.size()
       << " extinctions for a target of " << t.rho.size() << " bands";
    throw Error(ErrorCode::kInvalidArgument, os.str());
  }
}

// R_d at the target's radii, lit as the target was (eq. 3.1; disk: QdGaussians::disk_profile).
template <typename T>
void profile_at(const fit::ForwardModel& model, const PerceptualTarget& t, const T& albedo, const T& sigma_t,
                T* out) {
  if (t.source_radius_mm > 0)
    optics::qd_gaussians(albedo, sigma_t, model.eta, t.thickness_mm).disk_profile(t.disk, t.r_mm.size(), out);
  else
    model.profile(albedo, sigma_t, t.thickness_mm, t.r_mm, out);
}

}  // namespace

void PerceptualOptions::validate() const {
  require(!illuminant.empty(), "illuminant: empty (D65, A or planck:<kelvin>)");
  require(std::isfinite(reflectance_weight) && reflectance_weight >= 0, "reflectance_weight",
          reflectance_weight, "must be a finite number >= 0 (w_r of eq. 3.19)");
  require(std::isfinite(translucency_weight) && translucency_weight >= 0, "translucency_weight",
          translucency_weight, "must be a finite number >= 0 (w_t of eq. 3.19)");
  require(reflectance_weight > 0 || translucency_weight > 0, "reflectance_weight", reflectance_weight,
          "and translucency_weight are both 0: F̃ would be 0 for every recipe");
  require(std::isfinite(profile_r0_mm) && profile_r0_mm >= 0, "profile_r0_mm", profile_r0_mm, "must be >= 0");
  require(std::isfinite(profile_r1_mm) && profile_r1_mm >= 0, "profile_r1_mm", profile_r1_mm,
          "must be >= 0 (0: the end of the target's fit range)");
  require(profile_r1_mm == 0 || profile_r1_mm > profile_r0_mm, "profile_r1_mm", profile_r1_mm,
          "must be > profile_r0_mm");
  require(samples >= 3 && samples <= 10000, "samples", samples, "must be in [3, 10000]");
  require(max_iterations >= 1 && max_iterations <= 10000, "max_iterations", max_iterations,
          "must be in [1, 10000]");
}

PerceptualTarget prepare_target(const fit::ForwardModel& model, const Measurement& m,
                                const fit::MaterialFit& tf, const ColourSpace& colour,
                                const PerceptualOptions& o) {
  o.validate();
  model.validate();
  check_colour(colour);
  require(tf.bands.size() == m.bands.size(),
          "perceptual target: the fit's bands differ from the measurement's");
  require(!m.bands.empty(), "perceptual target: the measurement has no bands");
  PerceptualTarget t;
  t.sample = m.sample;
  t.thickness_mm = m.thickness_mm;
  double r1 = o.profile_r1_mm;
  for (std::size_t b = 0; b < m.bands.size(); ++b) {
    t.band_centres_nm.push_back(m.bands[b].centre_nm);
    t.rho.push_back(m.bands[b].rho);
    t.fit_albedo.push_back(tf.bands[b].albedo);
    t.fit_sigma_t_per_mm.push_back(tf.bands[b].sigma_t_per_mm);
    if (o.profile_r1_mm == 0) r1 = std::max(r1, tf.bands[b].range_mm[1]);
  }
  const double r0 = o.profile_r0_mm;
  if (!(r1 > r0)) {
    std::ostringstream os;
    os << "'" << m.sample << "': the profile range [" << r0 << ", " << r1
       << "] mm of eq. 3.20 is empty (set profile_r1_mm)";
    throw Error(ErrorCode::kInvalidArgument, os.str());
  }
  t.range_mm = {r0, r1};
  const std::size_t n = static_cast<std::size_t>(o.samples);
  t.r_mm.resize(n);
  t.weight.assign(n, 1.0 / static_cast<double>(n - 1));  // trapezoid on a uniform grid, / (r1 − r0)
  t.weight.front() *= 0.5;
  t.weight.back() *= 0.5;
  for (std::size_t i = 0; i < n; ++i)
    t.r_mm[i] = r0 + (r1 - r0) * static_cast<double>(i) / static_cast<double>(n - 1);

  // The unconstrained fit's profiles, lit as measured, extrapolated over the occluded first mm (§3.10).
  t.source_radius_mm = 0.5 * m.fibre_diameter_mm;
  if (t.source_radius_mm > 0) t.disk = optics::detail::disk_quadrature(t.r_mm, t.source_radius_mm);
  double peak = 0.0;
  t.profile.assign(m.bands.size(), std::vector<double>(n, 0.0));
  for (std::size_t b = 0; b < m.bands.size(); ++b) {
    profile_at(model, t, std::min(t.fit_albedo[b], kAlbedoMax), t.fit_sigma_t_per_mm[b], t.profile[b].data());
    for (double v : t.profile[b]) peak = std::max(peak, v);
  }
  if (!(peak > 0) || !std::isfinite(peak))
    throw Error(ErrorCode::kNumerical,
                "'" + m.sample + "': the extrapolated profiles have no positive value over eq. 3.20's range");
  t.white_scale_mm2 = 1.0 / peak;
  for (std::size_t b = 0; b < m.bands.size(); ++b)
    for (std::size_t i = 0; i < n; ++i)
      t.profile_mean_mm2 += t.weight[i] * t.profile[b][i] / static_cast<double>(m.bands.size());
  t.rho_lab = colour.to_lab(t.rho);
  std::vector<double> v(m.bands.size());
  t.profile_lab.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t b = 0; b < v.size(); ++b) v[b] = t.white_scale_mm2 * t.profile[b][i];
    t.profile_lab[i] = colour.to_lab(v);
  }
  return t;
}

void perceptual_residuals(const fit::ForwardModel& model, const PerceptualTarget& t,
                          const ColourSpace& colour, const PerceptualOptions& o,
                          const std::vector<double>& albedo, const std::vector<double>& sigma_t, double* out,
                          double* d_albedo, double* d_sigma_t) {
  check_parameters(t, albedo, sigma_t);
  const std::size_t nb = t.rho.size(), n = t.r_mm.size();
  const bool partials = d_albedo != nullptr || d_sigma_t != nullptr;
  // ρ and R_d per band, with their derivatives in (α, σt) when asked (a 2-dimensional ceres::Jet).
  std::vector<double> rho(nb), rho_a(nb, 0.0), rho_s(nb, 0.0);
  std::vector<std::vector<double>> prof(nb, std::vector<double>(n)), prof_a(nb), prof_s(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    const bool clamped = albedo[b] > kAlbedoMax;
    const double a = clamped ? kAlbedoMax : albedo[b];
    if (!partials) {
      rho[b] = model.rho(a, sigma_t[b], t.thickness_mm);
      profile_at(model, t, a, sigma_t[b], prof[b].data());
      continue;
    }
    using J = ceres::Jet<double, 2>;
    const J ja(a, 0), js(sigma_t[b], 1);
    const J r = model.rho(ja, js, t.thickness_mm);
    rho[b] = r.a;
    rho_a[b] = clamped ? 0.0 : r.v[0];
    rho_s[b] = r.v[1];
    std::vector<J> p(n);
    profile_at(model, t, ja, js, p.data());
    prof_a[b].resize(n);
    prof_s[b].resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      prof[b][i] = p[i].a;
      prof_a[b][i] = clamped ? 0.0 : p[i].v[0];
      prof_s[b][i] = p[i].v[1];
    }
  }
  // One residual g(v) = √weight · DE(to_lab(v), lab) and, for the partials, its gradient in the band
  // values v by central differences (the colour space is a black box), chained to (α, σt).
  std::vector<double> grad(nb);
  auto residual = [&](std::vector<double>& v, const Lab& lab, double scale, bool want_grad) {
    const double g = scale * colour.delta_e(colour.to_lab(v), lab);
    if (!want_grad) return g;
    for (std::size_t b = 0; b < nb; ++b) {
      const double x = v[b], h = 1e-6 * std::max(std::abs(x), 1e-4);
      v[b] = x + h;
      const double up = colour.delta_e(colour.to_lab(v), lab);
      v[b] = x - h;
      const double down = colour.delta_e(colour.to_lab(v), lab);
      v[b] = x;
      grad[b] = scale * (up - down) / (2 * h);
    }
    return g;
  };
  out[n] = residual(rho, t.rho_lab, std::sqrt(o.reflectance_weight), partials);
  if (partials)
    for (std::size_t b = 0; b < nb; ++b) {
      if (d_albedo) d_albedo[n * nb + b] = grad[b] * rho_a[b];
      if (d_sigma_t) d_sigma_t[n * nb + b] = grad[b] * rho_s[b];
    }
  // The replica's profiles are scaled to the target's mean level M̃ (as eq. 3.9 divides each profile
  // by its mean): k_r = k M̃ / M, M = (1/bands) Σ_λ Σ_i w_i R^λ(r_i), so only shape and colour count.
  double mean = 0.0;
  std::vector<double> mean_a(nb, 0.0), mean_s(nb, 0.0);
  for (std::size_t b = 0; b < nb; ++b)
    for (std::size_t i = 0; i < n; ++i) {
      mean += t.weight[i] * prof[b][i] / static_cast<double>(nb);
      if (partials) {
        mean_a[b] += t.weight[i] * prof_a[b][i] / static_cast<double>(nb);
        mean_s[b] += t.weight[i] * prof_s[b][i] / static_cast<double>(nb);
      }
    }
  if (!(mean > 0)) {  // no light at all: the largest distance a colour can have from each target colour
    std::vector<double> black(nb, 0.0);
    const Lab lab = colour.to_lab(black);
    for (std::size_t i = 0; i < n; ++i) {
      out[i] = std::sqrt(o.translucency_weight * t.weight[i]) * colour.delta_e(lab, t.profile_lab[i]);
      if (partials)
        for (std::size_t b = 0; b < nb; ++b) {
          if (d_albedo) d_albedo[i * nb + b] = 0.0;
          if (d_sigma_t) d_sigma_t[i * nb + b] = 0.0;
        }
    }
    return;
  }
  const double k = t.white_scale_mm2 * t.profile_mean_mm2 / mean;
  std::vector<double> v(nb);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t b = 0; b < nb; ++b) v[b] = k * prof[b][i];
    // eq. 3.20 as Σ_i w_i DE00(r_i)² (trapezoid rule, weights already / (r1 − r0))
    out[i] = residual(v, t.profile_lab[i], std::sqrt(o.translucency_weight * t.weight[i]), partials);
    if (!partials) continue;
    // ∂v_b/∂α_c = k (δ_bc ∂R_b/∂α_c − R_b ∂M/∂α_c / M), the same for σt.
    double gp = 0.0;
    for (std::size_t b = 0; b < nb; ++b) gp += grad[b] * prof[b][i];
    for (std::size_t c = 0; c < nb; ++c) {
      if (d_albedo) d_albedo[i * nb + c] = k * (grad[c] * prof_a[c][i] - gp * mean_a[c] / mean);
      if (d_sigma_t) d_sigma_t[i * nb + c] = k * (grad[c] * prof_s[c][i] - gp * mean_s[c] / mean);
    }
  }
}

PerceptualDistance perceptual_distance(const fit::ForwardModel& model, const PerceptualTarget& t,
                                       const ColourSpace& colour, const PerceptualOptions& o,
                                       const std::vector<double>& albedo,
                                       const std::vector<double>& sigma_t) {
  o.validate();
  model.validate();
  check_colour(colour);
  const std::size_t n = t.r_mm.size();
  // Unit weights, so the parts come out unweighted; F̃ is then weighted (eq. 3.19).
  PerceptualOptions unit = o;
  unit.reflectance_weight = 1.0;
  unit.translucency_weight = 1.0;
  std::vector<double> res(n + 1);
  perceptual_residuals(model, t, colour, unit, albedo, sigma_t, res.data());
  PerceptualDistance d;
  d.rho_delta_e = res[n];
  for (std::size_t i = 0; i < n; ++i) d.translucency += res[i] * res[i];
  d.total = o.reflectance_weight * d.rho_delta_e * d.rho_delta_e + o.translucency_weight * d.translucency;
  return d;
}

PerceptualDistance perceptual_distance(const fit::ForwardModel& model, const PerceptualTarget& t,
                                       const ColourSpace& colour, const PerceptualOptions& o,
                                       const fit::PigmentSet& pigments, const std::vector<double>& c) {
  check_band_centres(pigments.band_centres_nm, "the pigment set", t.band_centres_nm, "the perceptual target");
  std::vector<double> albedo, sigma_t;
  for (std::size_t b = 0; b < pigments.num_bands(); ++b) {
    const fit::MixedParameters mp = pigments.mix(c, b);
    albedo.push_back(mp.albedo());
    sigma_t.push_back(mp.sigma_t_per_mm());
  }
  return perceptual_distance(model, t, colour, o, albedo, sigma_t);
}

}  // namespace appfab::perceptual
