// The diffusion approximation (DA) that ends a volumetric path deep inside a granular aggregate
// (spec §5.2–5.4): reduced parameters, the switch distance, and the multipole exitance of an isotropic
// point source inside a slab with an index-matched boundary (eta = 1), with exact sampling of the exit
// radius.
//
// Contract
//   DiffusionParams::from(sigma_t_per_mm, albedo, g) (sigma_t > 0, albedo in [0, 1], g in (-1, 1)):
//     sigma'_s = (1 - g) albedo sigma_t, sigma'_t = sigma'_s + sigma_a, alpha' = sigma'_s / sigma'_t (§5.2),
//     D = 1 / (3 sigma'_t), sigma_tr = sqrt(3 sigma_a sigma'_t) (the classical effective transport
//     coefficient; the spec uses it undefined), z_b = 2 A D with A = 1 (eta = 1, §5.4), and the switch
//     distance d_DA = min(1 / sigma'_t, 0.5 / sigma_tr) (§5.3; 1 / sigma'_t when sigma_tr = 0). All in mm
//     or 1/mm. Error(kInvalidArgument) naming the argument.
//   Multipole(params, depth_mm, thickness_mm): a unit-power isotropic point source at depth_mm > 0 below
//     the top surface of a slab of thickness_mm > depth_mm (+infinity: half-space). The images of
//     Donner & Jensen 2005: real sources at z_r,i = 2i(d + 2 z_b) + z and virtual (negative) ones at
//     z_v,i = 2i(d + 2 z_b) - z - 2 z_b, i in [-N, N] (N = 0 for a half-space; otherwise until the
//     images are farther than 40 / sigma_tr, at most kMaxImagePairs pairs). Each monopole at signed
//     height h above a boundary plane sends the Fick flux F(h, rho) = h (1 + sigma_tr s) e^{-sigma_tr s} /
//     (4 pi s^3), s = sqrt(rho^2 + h^2), through it (total 0.5 sgn(h) e^{-sigma_tr |h|}).
//     top_flux(rho) / bottom_flux(rho): the exitance per mm^2 at distance rho_mm from the foot of the
//     source on the top (z = 0) / bottom (z = d) plane, clamped at >= 0. sample(u1, u2, u3) draws an exit
//     side and radius from the two leading positive images of each side (the pair nearest to it;
//     radii sampled exactly by inverting CDF(rho) = 1 - (h / s) e^{-sigma_tr (s - h)} with Lambert W0)
//     and returns the weight = (flux of all images) / (proposal density), so that E[weight] is the total
//     exitance of the DA (top + bottom) and E[weight; top] the top part. When the image count is capped
//     (slabs with little absorption), radii beyond 16 (d + 2 z_b) get weight 0: the truncated series is
//     wrong there, the true profile ~e^{-50}. total_top() / total_bottom() are
//     the sums of the images' totals.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace appfab::granular {

struct DiffusionParams {
  double sigma_t_per_mm = 1, albedo = 0.9, g = 0;
  double sigma_s_reduced_per_mm = 0, sigma_t_reduced_per_mm = 0, albedo_reduced = 0, sigma_a_per_mm = 0;
  double D_mm = 0, sigma_tr_per_mm = 0, z_b_mm = 0, d_da_mm = 0;
  static DiffusionParams from(double sigma_t_per_mm, double albedo, double g);
};

inline constexpr int kMaxImagePairs = 64;

struct DaSample {
  bool top = true;    // exit through the top plane (the one nearest to the source) or the bottom
  double rho_mm = 0;  // distance from the foot of the source on that plane
  double weight = 0;  // flux / proposal density (>= 0)
};

class Multipole {
 public:
  Multipole(const DiffusionParams& params, double depth_mm, double thickness_mm);
  double top_flux(double rho_mm) const;
  double bottom_flux(double rho_mm) const;
  double total_top() const;
  double total_bottom() const;
  DaSample sample(double u_side, double u_image, double u_radius) const;
  std::size_t image_count() const { return heights_.size(); }

 private:
  double flux(bool top, double rho_mm) const;
  double sigma_tr_ = 0, depth_ = 0, thickness_ = 0;
  double rho_cut_ = std::numeric_limits<double>::infinity();  // exit radii beyond get weight 0
  bool slab_ = false;
  // Monopoles: signed height z (below the top surface) and strength +1 / -1.
  std::vector<double> heights_, strengths_;
  // Proposals: (height above the plane > 0, total) of the two leading positive images per side.
  double prop_top_h_[2] = {0, 0}, prop_top_w_[2] = {0, 0}, prop_bot_h_[2] = {0, 0}, prop_bot_w_[2] = {0, 0};
};

// The Fick flux of one unit monopole at height h_mm through a plane at distance rho_mm, 1/mm^2.
double monopole_flux(double sigma_tr_per_mm, double h_mm, double rho_mm);
// The radius of a monopole's exitance at CDF value u in (0, 1): exact inverse (Lambert W0).
double monopole_sample_rho(double sigma_tr_per_mm, double h_mm, double u);

}  // namespace appfab::granular
