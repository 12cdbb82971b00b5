// Diffusion parameters and the point-source multipole (diffusion.h); spec §5.2–5.4, images of Donner &
// Jensen 2005 (eq. 7 there), closed forms of ../shared/notes/granular-media.md ("Diffusion pieces").
#include "appfab/granular/diffusion.h"

#include <algorithm>
#include <boost/math/special_functions/lambert_w.hpp>
#include <cmath>
#include <limits>
#include <numbers>

#include "appfab/core/error.h"

namespace appfab::granular {

DiffusionParams DiffusionParams::from(double sigma_t_per_mm, double albedo, double g) {
  require(std::isfinite(sigma_t_per_mm) && sigma_t_per_mm > 0, "sigma_t_per_mm", sigma_t_per_mm,
          "must be finite and > 0");
  require(albedo >= 0 && albedo <= 1, "albedo", albedo, "must be in [0, 1]");
  require(g > -1 && g < 1, "g", g, "must be in (-1, 1)");
  DiffusionParams p;
  p.sigma_t_per_mm = sigma_t_per_mm;
  p.albedo = albedo;
  p.g = g;
  p.sigma_a_per_mm = (1 - albedo) * sigma_t_per_mm;
  p.sigma_s_reduced_per_mm = (1 - g) * albedo * sigma_t_per_mm;            // §5.2
  p.sigma_t_reduced_per_mm = p.sigma_s_reduced_per_mm + p.sigma_a_per_mm;  // §5.2
  p.albedo_reduced = p.sigma_s_reduced_per_mm / p.sigma_t_reduced_per_mm;  // §5.2
  p.D_mm = 1 / (3 * p.sigma_t_reduced_per_mm);
  p.sigma_tr_per_mm = std::sqrt(3 * p.sigma_a_per_mm * p.sigma_t_reduced_per_mm);
  p.z_b_mm = 2 * p.D_mm;                     // z_b = 2 A D, A = 1 at eta = 1 (§5.4)
  p.d_da_mm = 1 / p.sigma_t_reduced_per_mm;  // §5.3
  if (p.sigma_tr_per_mm > 0) p.d_da_mm = std::min(p.d_da_mm, 0.5 / p.sigma_tr_per_mm);
  return p;
}

double monopole_flux(double sigma_tr, double h, double rho) {
  const double s = std::sqrt(rho * rho + h * h);
  return h * (1 + sigma_tr * s) * std::exp(-sigma_tr * s) / (4 * std::numbers::pi * s * s * s);
}

double monopole_sample_rho(double sigma_tr, double h, double u) {
  // CDF(rho) = 1 - (h / s) e^{-sigma_tr (s - h)}: with x = sigma_tr s, x e^x = sigma_tr h e^{sigma_tr h} / (1
  // - u).
  double s;
  if (sigma_tr * h < 1e-12) {
    s = h / (1 - u);
  } else {
    const double y = std::log(sigma_tr * h) + sigma_tr * h - std::log1p(-u);  // log of W's argument
    double x;
    if (y < 700) {
      x = boost::math::lambert_w0(std::exp(y));
    } else {  // x + ln x = y by Newton from x = y - ln y (W's argument would overflow)
      x = y - std::log(y);
      for (int i = 0; i < 50; ++i) {
        const double step = (x + std::log(x) - y) / (1 + 1 / x);
        x -= step;
        if (std::fabs(step) < 1e-15 * x) break;
      }
    }
    s = std::max(x / sigma_tr, h);
  }
  return std::sqrt(std::max(0.0, s * s - h * h));
}

Multipole::Multipole(const DiffusionParams& p, double depth_mm, double thickness_mm)
    : sigma_tr_(p.sigma_tr_per_mm), depth_(depth_mm), thickness_(thickness_mm) {
  require(std::isfinite(depth_mm) && depth_mm > 0, "depth_mm", depth_mm, "must be finite and > 0");
  require(thickness_mm > depth_mm, "thickness_mm", thickness_mm, "must be > depth_mm (+inf: half-space)");
  slab_ = std::isfinite(thickness_mm);
  const double z = depth_mm, zb = p.z_b_mm;
  // i = 0: the real source and its mirror in the top extrapolated boundary (Donner & Jensen 2005).
  heights_ = {z, -z - 2 * zb};
  strengths_ = {1, -1};
  if (slab_) {
    const double period = 2 * (thickness_mm + 2 * zb);
    bool capped = true;
    for (int i = 1; i <= kMaxImagePairs; ++i) {
      for (int sgn : {1, -1}) {
        const double shift = sgn * i * period;
        heights_.push_back(shift + z);
        strengths_.push_back(1);
        heights_.push_back(shift - z - 2 * zb);
        strengths_.push_back(-1);
      }
      if (sigma_tr_ > 0 && (i * period - thickness_mm) * sigma_tr_ > 40) {
        capped = false;
        break;
      }
    }
    // With the image count capped, the truncated series is accurate only well inside the nearest
    // missing image (distance ~ kMaxImagePairs 2L): beyond, its integral tends to that of the first
    // pair (1 without absorption, the sum of the kept images' totals, which is wrong for a slab). The
    // true slab profile decays as e^{-pi rho / L} there, so exit radii beyond 16 L get weight 0
    // (e^{-50}: nothing is lost).
    if (capped) rho_cut_ = 0.25 * kMaxImagePairs * (thickness_mm + 2 * zb);
    // Bottom proposals: the real source (height d - z above the bottom plane, seen from below) and its
    // mirror in the bottom extrapolated boundary (z_v,1 = 2d + 2 z_b - z: height d + 2 z_b - z).
    prop_bot_h_[0] = thickness_mm - z;
    prop_bot_h_[1] = thickness_mm + 2 * zb - z;
  }
  prop_top_h_[0] = z;
  prop_top_h_[1] = z + 2 * zb;
  for (int k = 0; k < 2; ++k) {
    prop_top_w_[k] = 0.5 * std::exp(-sigma_tr_ * prop_top_h_[k]);
    prop_bot_w_[k] = slab_ ? 0.5 * std::exp(-sigma_tr_ * prop_bot_h_[k]) : 0.0;
  }
}

double Multipole::flux(bool top, double rho) const {
  double sum = 0;
  for (std::size_t i = 0; i < heights_.size(); ++i) {
    // Top plane z = 0, outward -z: a source at depth z has height z above it (seen from inside).
    // Bottom plane z = d, outward +z: height d - z.
    const double h = top ? heights_[i] : thickness_ - heights_[i];
    sum += strengths_[i] * monopole_flux(sigma_tr_, h, rho);
  }
  return std::max(0.0, sum);
}

double Multipole::top_flux(double rho_mm) const { return flux(true, rho_mm); }
double Multipole::bottom_flux(double rho_mm) const { return slab_ ? flux(false, rho_mm) : 0.0; }

double Multipole::total_top() const {
  double sum = 0;
  for (std::size_t i = 0; i < heights_.size(); ++i) {
    const double h = heights_[i];
    sum += strengths_[i] * 0.5 * (h > 0 ? 1 : -1) * std::exp(-sigma_tr_ * std::fabs(h));
  }
  return sum;
}

double Multipole::total_bottom() const {
  if (!slab_) return 0;
  double sum = 0;
  for (std::size_t i = 0; i < heights_.size(); ++i) {
    const double h = thickness_ - heights_[i];
    sum += strengths_[i] * 0.5 * (h > 0 ? 1 : -1) * std::exp(-sigma_tr_ * std::fabs(h));
  }
  return sum;
}

DaSample Multipole::sample(double u_side, double u_image, double u_radius) const {
  const double wt = prop_top_w_[0] + prop_top_w_[1], wb = prop_bot_w_[0] + prop_bot_w_[1];
  DaSample s;
  s.top = u_side * (wt + wb) < wt;
  const double* h = s.top ? prop_top_h_ : prop_bot_h_;
  const double* w = s.top ? prop_top_w_ : prop_bot_w_;
  const double side_total = w[0] + w[1];
  const int k = u_image * side_total < w[0] ? 0 : 1;
  s.rho_mm = monopole_sample_rho(sigma_tr_, h[k], u_radius);
  if (s.rho_mm > rho_cut_) {
    s.weight = 0;
    return s;
  }
  // Proposal density per mm^2 on the chosen side (mixture of the two monopoles' normalised exitances)
  // times the side's probability: (w0 F0 / (w0) + ...) = (F0 + F1) / (wt + wb) once the totals cancel.
  const double prop =
      (monopole_flux(sigma_tr_, h[0], s.rho_mm) + monopole_flux(sigma_tr_, h[1], s.rho_mm)) / (wt + wb);
  const double full = flux(s.top, s.rho_mm);
  s.weight = prop > 0 ? full / prop : 0.0;
  return s;
}

}  // namespace appfab::granular
