// The reference (oracle) implementation of the quantized-diffusion Gaussians: the straightforward
// evaluation that the fast path of appfab/optics/qd.h must reproduce (qd_test compares them to
// 1e-6 relative over the parameter grid, values and Jet derivatives). Private to the optics module
// and its tests; not used by the library itself.
//
// It evaluates every image of the slab within 8 standard deviations with an 80-level continued
// fraction for erfcx (A&S 7.1.14), all in the scalar type T (Jets included), and evaluates the
// profile as a direct sum. Same time grid, constants and formulas as qd.h (note §2, §3).
#pragma once

#include <cmath>
#include <numbers>

#include "appfab/optics/qd.h"

namespace appfab::optics::reference {

// erfcx(x) = e^{x^2} erfc(x), x >= 0: direct product below x = 2, above it the Laplace continued
// fraction erfcx(x) = (1/sqrt(pi)) / (x + (1/2)/(x + 1/(x + (3/2)/(x + ...)))) evaluated backwards
// (Abramowitz & Stegun 7.1.14); 80 levels converge to double precision for x >= 2.
inline double erfcx_cf(double x) {
  if (x < 2) return std::exp(x * x) * std::erfc(x);
  double f = x;
  for (int k = 80; k >= 1; --k) f = x + 0.5 * k / f;
  return 1 / (f * std::sqrt(std::numbers::pi));
}
template <typename T>
T erfcx_cf_t(const T& x) {
  const double a = detail::value_of(x);
  const double f = erfcx_cf(a);
  return detail::chain(x, f, 2 * a * f - 2 / std::sqrt(std::numbers::pi));
}

template <typename T>
QdGaussians<T> qd_gaussians_reference(const T& albedo, const T& sigma_t_per_mm, double eta,
                                      double thickness_mm) {
  using std::exp;
  using std::sqrt;
  const double alpha_d = detail::value_of(albedo), sigma_t_d = detail::value_of(sigma_t_per_mm);
  detail::validate_qd_arguments(alpha_d, sigma_t_d, eta, thickness_mm);
  const auto& bc = detail::boundary_constants(eta);
  const bool slab = std::isfinite(thickness_mm);
  const double d = thickness_mm;

  const T& st = sigma_t_per_mm;
  const T sigma_a = (1.0 - albedo) * st;
  const T sigma_s = albedo * st;
  const T D = (2.0 * sigma_a + sigma_s) / (3.0 * st * st);  // Grosjean, note §1
  const T zb = 2.0 * bc.a * D;                              // extrapolation distance, note §1
  const T src = albedo * st;                                // Q(z) = alpha sigma_t e^{-sigma_t z}

  // F(v, m) = ∫_0^inf Q(z) G1(v; z + m) dz  (note §2, stable erfcx form for x >= 0).
  auto F = [&](const T& v, const T& m) -> T {
    const T s2v = sqrt(2.0 * v);
    const T x = (m + st * v) / s2v;
    if (detail::value_of(x) >= 0) return 0.5 * src * exp(-m * m / (2.0 * v)) * erfcx_cf_t(x);
    return 0.5 * src * exp(st * m + st * st * v / 2.0) * detail::erfc_t(x);
  };
  // K(v, m) = flux kernel / D = sigma_t [alpha G1(v; m) - F(v, m)]  (note §2, by parts).
  auto G1 = [&](const T& v, const T& m) -> T {
    return exp(-m * m / (2.0 * v)) / sqrt(std::numbers::pi * 2.0 * v);
  };
  auto K = [&](const T& v, const T& m) -> T { return st * (albedo * G1(v, m) - F(v, m)); };

  QdGaussians<T> out;
  const double sigma_a_d = (1 - alpha_d) * sigma_t_d;
  const double zb_d = detail::value_of(zb);
  const double L_d = slab ? d + 2 * zb_d : 0;
  const T L = slab ? T(d) + 2.0 * zb : T(0.0);
  const T att_d = slab ? exp(-st * d) : T(0.0);

  double t_lo = 0, t_hi = detail::kQdFirstStep;  // optical path length tau * sigma_t
  for (int i = 0; i < detail::kQdMaxGaussians; ++i) {
    const T tau_lo = t_lo / st, tau_hi = t_hi / st;
    // w_i = ∫ e^{-sigma_a tau} dtau = e^{-sigma_a tau_lo} (1 - e^{-sigma_a dtau}) / sigma_a  (note §2)
    const T w = exp(-sigma_a * tau_lo) * (-detail::expm1_t(-sigma_a * (tau_hi - tau_lo))) / sigma_a;
    // log-mean time (note §4.1); the first interval [0, tau_1] uses its mid-time (negligible weight).
    const T v = (t_lo == 0) ? D * tau_hi : 2.0 * D * (tau_hi - tau_lo) / std::log(t_hi / t_lo);
    const double v_d = detail::value_of(v);

    T w_phi(0.0), w_e(0.0);
    if (!slab) {
      w_phi = F(v, T(0.0)) - F(v, 2.0 * zb);
      w_e = D * (K(v, T(0.0)) + K(v, 2.0 * zb));
    } else {
      auto Fd = [&](const T& m) { return F(v, m) - att_d * F(v, m + d); };
      auto Kd = [&](const T& m) { return K(v, m) - att_d * K(v, m + d); };
      const int J = int(std::ceil((8 * std::sqrt(v_d) + d + 4 * zb_d) / (2 * L_d))) + 1;
      for (int j = -J; j <= J; ++j) {
        const T m = 2.0 * double(j) * L;
        w_phi += Fd(m) - Fd(2.0 * zb - m);      // fluence image subtracts (note §6)
        w_e += D * (Kd(m) + Kd(2.0 * zb - m));  // flux image adds
      }
    }
    out.weight.push_back(albedo * w * (bc.c_phi * w_phi + bc.c_e * w_e));
    out.variance_mm2.push_back(v);

    const bool absorbed = sigma_a_d * (t_hi / sigma_t_d) > 40;
    const bool drained = slab && v_d > 8.2 * L_d * L_d;  // (pi/L)^2 v/2 > 40: slowest mode gone
    if (absorbed || drained) break;
    t_lo = t_hi;
    t_hi *= detail::kQdRatio;
  }
  return out;
}

// Direct sum of the Gaussians at r_mm (the reference for QdGaussians::profile).
template <typename T>
T qd_profile_reference(const QdGaussians<T>& g, double r_mm) {
  using std::exp;
  T sum(0.0);
  const double r2 = r_mm * r_mm;
  for (std::size_t i = 0; i < g.weight.size(); ++i) {
    const T& v = g.variance_mm2[i];
    if (r2 > 1400 * detail::value_of(v)) continue;  // e^{-700}: below the smallest normal double
    sum += g.weight[i] * exp(-r2 / (2.0 * v)) / (2.0 * std::numbers::pi * v);
  }
  return sum;
}

}  // namespace appfab::optics::reference
