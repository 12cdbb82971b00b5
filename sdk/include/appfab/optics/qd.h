// Quantized diffusion (d'Eon & Irving 2011) radial reflectance profile R_d^QD(alpha, sigma_t, d; r) of
// spec eq. 3.1, with the finite-thickness multipole images of Donner & Jensen 2005.
//
// Contract
//   qd_profile(albedo, sigma_t_per_mm, eta, thickness_mm, r_mm) -> R(r) in 1/mm^2: the radiant exitance
//   leaving the top surface at distance r_mm from a unit-power pencil beam that has ENTERED the medium
//   (entry Fresnel not included; exit Fresnel included through the boundary constants C_phi, C_E).
//   Multiple scattering only (the QD profile is proportional to albedo^2, single scattering is not
//   included, as in d'Eon & Irving's decoupling). Its integral 2 pi ∫ R r dr is qd_total().
//   Parameters are the spec's reduced ones (§3.3): albedo in (0, 1), sigma_t_per_mm in [1e-9, 1e9]
//   (reduced extinction; detail::kQdMaxSigmaTPerMm), eta = n_medium / n_outside in (1/3, 3] (default
//   silicone 1.41), thickness_mm > 0 or +infinity (semi-infinite). The slab has the same interface (eta) at
//   top and bottom. r_mm >= 0. Templated on the scalar type so that ceres::Jet differentiates through it
//   (albedo and sigma_t_per_mm may be Jets; eta, d and r are data). The vector overload evaluates many radii
//   with one set of Gaussians (the expensive part) and is what a fitter should call. Errors:
//   Error(kInvalidArgument) naming the parameter and value when out of range.
//
// Model (formulas from ../shared/notes/quantized-diffusion.md, cited by section; equations checked
// there against the extended-source dipole, adding-doubling and MCML):
//   sigma_a = (1 - alpha) sigma_t, sigma_s = alpha sigma_t; Grosjean D = (2 sigma_a + sigma_s)/(3 sigma_t^2)
//   [Habel et al. 2013 eq. 16]; A = (1 + 3C2)/(1 - 2C1), z_b = 2 A D, C_phi = (1 - 2C1)/4,
//   C_E = (1 - 3C2)/2 [Habel et al. 2013 Table 2] with exact (quadrature) Fresnel moments (fresnel.h).
//   Time quantisation (note §2, §4.1, §5): path-length intervals tau_0 = 0, tau_1 = 1e-6 / sigma_t,
//   tau_{i+1} = 1.15 tau_i; weight w_i = ∫ e^{-sigma_a tau} dtau over the interval; variance
//   v_i = 2 D (tau_{i+1} - tau_i) / ln(tau_{i+1}/tau_i) (log-mean time; the public codes' arithmetic
//   mid-time is 1.9 % low for ratio 1.618, note §4.1). The grid scales with 1/sigma_t, so it is fixed in
//   optical units and smooth in the parameters. Gaussians stop once e^{-sigma_a tau} < e^{-40} or, for a
//   slab, once the slab's slowest mode has decayed by e^{-40} (v > 8.2 L^2, L = d + 2 z_b).
//   Extended exponential source, closed-form 1-D weights with erfcx (note §2; erfcx by Cody's rational
//   Chebyshev approximations, Math. Comp. 23 (1969) 631, relative error ~1e-16); images of the slab with
//   period 2L (note §3), added pairwise (j, -j) until a proven bound on all the remaining images is
//   below kQdImageTolerance (1e-12) of the Gaussian's weight (bound in qd_gaussians below).
//   Constants: 1.15 ratio and 1e-6 first step give < 0.03 % quantisation error up to sigma_tr r = 5
//   (note §4.1, table "QDc"; confirmed by qd_test against direct quadrature of the extended-source dipole).
#pragma once

#include <ceres/jet.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/optics/fresnel.h"

namespace appfab::optics {

namespace detail {
struct DiskQuadrature;
}

// The profile as a sum of 2-D Gaussians: R(r) = sum_i weight[i] exp(-r^2 / (2 v_i)) / (2 pi v_i).
template <typename T>
struct QdGaussians {
  std::vector<T> weight;        // dimensionless, sum = total exitance per entering power
  std::vector<T> variance_mm2;  // v_i in mm^2
  T operator()(double r_mm) const;
  // R at every r_mm (each finite, >= 0) into out[0 .. r_mm.size()). The fast path a fitter should
  // call: the Gaussians are evaluated in double (Jet derivatives accumulated by hand) and, on runs of
  // equally spaced radii, by the exact recurrence g(r + h) = g(r) q(r), q(r + h) = q(r) e^{-h^2/v}
  // instead of one exp per Gaussian and radius (restarted every kQdRunLength radii).
  void profile(std::span<const double> r_mm, T* out) const;
  // The profile of a source spread uniformly over a disk of source_radius_mm (> 0) centred on r = 0
  // (the §3.4 instrument's 1 mm fibre), per unit total power: R averaged over the disk's points,
  //   R_disk(r) = 1/(pi a^2) ∫_{|s| < a} R(|p - s|) ds = ∫ R(t) p_r(t) dt,  |p| = r,
  // with p_r(t) = 2 t theta_r(t) / (pi a^2) the density of the distance t = |p - s| (theta_r(t): the
  // half angle of the arc of radius t about p inside the disk), by Gauss-Legendre quadrature in the
  // arc's angle (detail::disk_quadrature; relative error < 2e-6 for r >= a + 0.4 mm on the profiles
  // of §3.3's range, ~1e-3 on the disk itself, r <= a; qd_test). Tends to profile() as
  // source_radius_mm -> 0.
  void disk_profile(std::span<const double> r_mm, double source_radius_mm, T* out) const;
  // The same with a quadrature prepared once (detail::disk_quadrature) for n_radii radii.
  void disk_profile(const detail::DiskQuadrature& quadrature, std::size_t n_radii, T* out) const;
  T total() const;
};

template <typename T>
QdGaussians<T> qd_gaussians(const T& albedo, const T& sigma_t_per_mm, double eta, double thickness_mm);

template <typename T>
T qd_profile(const T& albedo, const T& sigma_t_per_mm, double eta, double thickness_mm, double r_mm) {
  return qd_gaussians(albedo, sigma_t_per_mm, eta, thickness_mm)(r_mm);
}

std::vector<double> qd_profile(double albedo, double sigma_t_per_mm, double eta, double thickness_mm,
                               std::span<const double> r_mm);
// The profile under a uniform disk source of source_radius_mm (0: the pencil beam, qd_profile).
std::vector<double> qd_disk_profile(double albedo, double sigma_t_per_mm, double eta, double thickness_mm,
                                    double source_radius_mm, std::span<const double> r_mm);

// 2 pi ∫_0^inf R(r) r dr, the multiple-scattering exitance per entering power.
template <typename T>
T qd_total(const T& albedo, const T& sigma_t_per_mm, double eta, double thickness_mm) {
  return qd_gaussians(albedo, sigma_t_per_mm, eta, thickness_mm).total();
}

// ---------------------------------------------------------------------------------------------------
// Implementation.
namespace detail {

inline double value_of(double x) { return x; }
template <typename S, int N>
double value_of(const ceres::Jet<S, N>& x) {
  return x.a;
}
// f(x) given its value f and derivative df at value_of(x).
inline double chain(double, double f, double) { return f; }
template <typename S, int N>
ceres::Jet<S, N> chain(const ceres::Jet<S, N>& x, double f, double df) {
  return ceres::Jet<S, N>(f, df * x.v);
}

// Scaled complementary error function erfcx(x) = e^{x^2} erfc(x) for x >= 0, relative error ~1e-16:
// W. J. Cody, "Rational Chebyshev approximations for the error function", Math. Comp. 23 (1969)
// 631-637 (the coefficients of his CALERF, netlib specfun): the product e^{x^2} erfc(x) below
// x = 0.46875 (both factors accurate there), erfcx as a rational function on [0.46875, 4], and
// (1/sqrt(pi) - R(1/x^2)/x^2)/x above 4.
inline double erfcx(double x) {
  if (x < 0.46875) return std::exp(x * x) * std::erfc(x);
  if (x <= 4) {
    constexpr double c[9] = {5.64188496988670089e-1, 8.88314979438837594e0, 6.61191906371416295e1,
                             2.98635138197400131e2,  8.81952221241769090e2, 1.71204761263407058e3,
                             2.05107837782607147e3,  1.23033935479799725e3, 2.15311535474403846e-8};
    constexpr double d[8] = {1.57449261107098347e1, 1.17693950891312499e2, 5.37181101862009858e2,
                             1.62138957456669019e3, 3.29079923573345963e3, 4.36261909014324716e3,
                             3.43936767414372164e3, 1.23033935480374942e3};
    double num = c[8] * x, den = x;
    for (int i = 0; i < 7; ++i) {
      num = (num + c[i]) * x;
      den = (den + d[i]) * x;
    }
    return (num + c[7]) / (den + d[7]);
  }
  constexpr double p[6] = {3.05326634961232344e-1, 3.60344899949804439e-1, 1.25781726111229246e-1,
                           1.60837851487422766e-2, 6.58749161529837803e-4, 1.63153871373020978e-2};
  constexpr double q[5] = {2.56852019228982242e0, 1.87295284992346047e0, 5.27905102951428412e-1,
                           6.05183413124413191e-2, 2.33520497626869185e-3};
  const double z = 1 / (x * x);
  double num = p[5] * z, den = z;
  for (int i = 0; i < 4; ++i) {
    num = (num + p[i]) * z;
    den = (den + q[i]) * z;
  }
  return (1 / std::sqrt(std::numbers::pi) - z * (num + p[4]) / (den + q[4])) / x;
}
template <typename T>
T erfcx_t(const T& x) {
  const double a = value_of(x);
  const double f = erfcx(a);
  return chain(x, f, 2 * a * f - 2 / std::sqrt(std::numbers::pi));  // d/dx erfcx = 2x erfcx - 2/sqrt(pi)
}
template <typename T>
T erfc_t(const T& x) {
  const double a = value_of(x);
  return chain(x, std::erfc(a), -2 / std::sqrt(std::numbers::pi) * std::exp(-a * a));
}
template <typename T>
T expm1_t(const T& x) {
  const double a = value_of(x);
  return chain(x, std::expm1(a), std::exp(a));
}

// Number of derivative components of T (0 for double) and access to them.
template <typename T>
inline constexpr int kJetSize = 0;
template <typename S, int N>
inline constexpr int kJetSize<ceres::Jet<S, N>> = N;
inline double derivative_of(double, int) { return 0; }
template <typename S, int N>
double derivative_of(const ceres::Jet<S, N>& x, int k) {
  return x.v[k];
}
inline void set_derivative(double&, int, double) {}
template <typename S, int N>
void set_derivative(ceres::Jet<S, N>& x, int k, double d) {
  x.v[k] = d;
}

// Fresnel boundary constants, cached per thread for the last eta (the quadrature costs ~2 µs).
struct BoundaryConstants {
  double eta = 0, a = 0, c_phi = 0, c_e = 0;
};
const BoundaryConstants& boundary_constants(double eta);

// The extinction range the profile is evaluated in, 1/mm: mean free paths from 1 pm to 1000 km, far
// beyond any material (the fitters stay in [1e-6, 1e6]); the arithmetic holds from 1e-100 to 1e100.
constexpr double kQdMinSigmaTPerMm = 1e-9, kQdMaxSigmaTPerMm = 1e9;
void validate_qd_arguments(double albedo, double sigma_t_per_mm, double eta, double thickness_mm);

// Sum of the Gaussians (amplitude amp_i = weight_i / (2 pi v_i), exponent b_i = -1 / (2 v_i)) at
// every r, in double; dA/dB hold the derivative parts (N components each, component-major):
// out_value[j] = sum_i amp_i g_i(r_j), out_deriv[k][j] = sum_i (dA[k][i] + r_j^2 dB[k][i]) g_i(r_j)
// with g_i(r) = e^{b_i r^2} and dB[k][i] = amp_i d(b_i)_k. N = 0 evaluates values only.
void sum_gaussians(std::span<const double> amp, std::span<const double> b, int n_deriv, const double* dA,
                   const double* dB, std::span<const double> r_mm, double* out_value, double* out_deriv);

constexpr double kQdFirstStep = 1e-6;  // tau_1 sigma_t (note §5 step 2)
constexpr double kQdRatio = 1.15;      // tau_{i+1} / tau_i (note §4.1 "QDc")
constexpr int kQdMaxGaussians = 400;
// Slab images stop once the proven bound on the sum of all remaining ones is below this fraction of
// the Gaussian's weight accumulated so far (see qd_gaussians).
constexpr double kQdImageTolerance = 1e-12;
// exp(-sigma_t d) below which the bottom-truncation terms of the finite source (sigma_t d > 41.4) are
// dropped: they are this factor times kernels of the kept terms' size, relative effect about
// 1e-18 sigma_t^2 v_max ~ 3e-17 / (1 - alpha), below 3e-12 for alpha <= 0.99999.
constexpr double kQdAttenuationFloor = 1e-18;
constexpr int kQdRunLength = 64;  // radii per recurrence restart (rounding grows ~ run^2 ulp)

// Disk source (QdGaussians::disk_profile): Gauss-Legendre nodes per quadrature part.
constexpr int kQdDiskNodes = 12;
// The quadrature of R_disk(r_j) = sum_k weight[k] R(t[k]) over owner[k] == j, for a disk of
// radius_mm: for r > a the distance t = r + a cos(phi), phi in (0, pi), weight
// 2 t theta(t) a sin(phi) / (pi a^2) dphi; for r <= a the full circles t in (0, a - r) (weight
// 2 t / a^2 dt) and the arcs t = a + r cos(phi). Nodes are ordered node-major for r > a, so that
// equally spaced r_mm give equally spaced runs of t (the fast path of profile()).
// Error(kInvalidArgument) for a radius that is not finite and > 0 or a radius r_j < 0.
struct DiskQuadrature {
  std::vector<double> t, weight;
  std::vector<std::size_t> owner;
};
DiskQuadrature disk_quadrature(std::span<const double> r_mm, double radius_mm);

}  // namespace detail

template <typename T>
QdGaussians<T> qd_gaussians(const T& albedo, const T& sigma_t_per_mm, double eta, double thickness_mm) {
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
  const T half_src = 0.5 * albedo * st;                     // Q(z) = alpha sigma_t e^{-sigma_t z}
  const T D_c_e = D * bc.c_e;

  const double sigma_a_d = (1 - alpha_d) * sigma_t_d;
  const double zb_d = detail::value_of(zb), D_d = detail::value_of(D);
  const double L_d = slab ? d + 2 * zb_d : 0;
  const T L = slab ? T(d) + 2.0 * zb : T(0.0);
  const T att_d = slab ? exp(-st * d) : T(0.0);
  const bool bottom = slab && detail::value_of(att_d) > detail::kQdAttenuationFloor;

  QdGaussians<T> out;
  out.weight.reserve(200);
  out.variance_mm2.reserve(200);
  double t_lo = 0, t_hi = detail::kQdFirstStep;  // optical path length tau * sigma_t
  for (int i = 0; i < detail::kQdMaxGaussians; ++i) {
    const T tau_lo = t_lo / st, tau_hi = t_hi / st;
    // w_i = ∫ e^{-sigma_a tau} dtau = e^{-sigma_a tau_lo} (1 - e^{-sigma_a dtau}) / sigma_a  (note §2)
    const T w = exp(-sigma_a * tau_lo) * (-detail::expm1_t(-sigma_a * (tau_hi - tau_lo))) / sigma_a;
    // log-mean time (note §4.1); the first interval [0, tau_1] uses its mid-time (negligible weight).
    const T v = (t_lo == 0) ? D * tau_hi : 2.0 * D * (tau_hi - tau_lo) / std::log(t_hi / t_lo);
    const double v_d = detail::value_of(v);

    // Per-Gaussian constants of the 1-D kernels at a signed image offset m (note §2):
    //   E = e^{-m^2/(2v)}, x = (m + sigma_t v)/sqrt(2v), F = (alpha sigma_t/2) E erfcx(x),
    //   G1 = E / sqrt(2 pi v), K = sigma_t (alpha G1 - F);
    // the point adds C_phi s_F F + C_E D s_K K to the Gaussian's weight (before alpha w_i).
    const T inv_2v = 0.5 / v;
    const T inv_s2v = sqrt(inv_2v);
    const T inv_s2piv = inv_s2v / std::sqrt(std::numbers::pi);
    const T stv = st * v;
    const T half_st2v = 0.5 * st * stv;
    auto point = [&](const T& m, double s_f, double s_k) -> T {
      const T x = (m + stv) * inv_s2v;
      const T E = exp(-m * m * inv_2v);
      // P = E erfcx(x), formed without overflow (note §6)
      const T P =
          detail::value_of(x) >= 0 ? E * detail::erfcx_t(x) : exp(st * m + half_st2v) * detail::erfc_t(x);
      const T F = half_src * P;
      const T K = st * (albedo * E * inv_s2piv - F);
      return (s_f * bc.c_phi) * F + s_k * (D_c_e * K);
    };

    T wR(0.0);
    if (!slab) {
      wR = point(T(0.0), 1, 1) + point(2.0 * zb, -1, 1);  // fluence image subtracts, flux adds (note §6)
    } else {
      // Finite source on [0, d]: F_d(m) = F(m) - e^{-sigma_t d} F(m + d), K_d likewise (note §3).
      auto image = [&](const T& m) {
        T s = point(m, 1, 1) + point(2.0 * zb - m, -1, 1);
        if (bottom) s -= att_d * (point(m + d, 1, 1) + point(2.0 * zb - m + d, -1, 1));
        return s;
      };
      wR = image(T(0.0));
      // Images j = ±1, ±2, ...: the four families of offsets m = 2jL and 2 z_b - 2jL (source segments
      // [m, m + d]) excluded after level J all lie at distance >= delta = (2J + 1) L from the
      // surface, growing by 2L per level. Each excluded segment contributes at most
      //   alpha (1 - e^{-sigma_t d}) [C_phi G1(v; delta) + C_E D delta/v G1(v; delta)]
      // (Q integrates to alpha (1 - e^{-sigma_t d}) over [0, d]; G1 and u G1(u) decrease beyond
      // u = sqrt(v)), and successive levels shrink by rho <= (1 + 2L/delta) e^{-2L(delta + L)/v},
      // so the four tails together are at most 4 b(delta) / (1 - rho) once rho < 1/2.
      const double source_mass = alpha_d * (1 - detail::value_of(att_d));
      for (int j = 1; j < 100000; ++j) {
        const T m = 2.0 * double(j) * L;
        wR += image(m) + image(-m);
        const double delta = (2 * j + 1) * L_d;
        if (delta * delta < v_d) continue;
        const double rho = (1 + 2 * L_d / delta) * std::exp(-2 * L_d * (delta + L_d) / v_d);
        if (rho >= 0.5) continue;
        const double g1 = std::exp(-delta * delta / (2 * v_d)) / std::sqrt(2 * std::numbers::pi * v_d);
        const double tail = 4 * source_mass * (bc.c_phi + bc.c_e * D_d * delta / v_d) * g1 / (1 - rho);
        if (tail <= detail::kQdImageTolerance * std::abs(detail::value_of(wR))) break;
      }
    }
    out.weight.push_back(albedo * w * wR);
    out.variance_mm2.push_back(v);

    const bool absorbed = sigma_a_d * (t_hi / sigma_t_d) > 40;
    const bool drained = slab && v_d > 8.2 * L_d * L_d;  // (pi/L)^2 v/2 > 40: slowest mode gone
    if (absorbed || drained) break;
    t_lo = t_hi;
    t_hi *= detail::kQdRatio;
  }
  return out;
}

template <typename T>
void QdGaussians<T>::profile(std::span<const double> r_mm, T* out) const {
  constexpr int N = detail::kJetSize<T>;
  const std::size_t n = weight.size();
  std::vector<double> amp(n), b(n), dA(std::size_t(N) * n), dB(std::size_t(N) * n);
  for (std::size_t i = 0; i < n; ++i) {
    // amp = w / (2 pi v), b = -1/(2v): d amp = amp (dw/w - dv/v) = dw/(2 pi v) - amp dv/v,
    // d b = dv / (2 v^2).
    const double w = detail::value_of(weight[i]), v = detail::value_of(variance_mm2[i]);
    amp[i] = w / (2 * std::numbers::pi * v);
    b[i] = -0.5 / v;
    for (int k = 0; k < N; ++k) {
      const double dw = detail::derivative_of(weight[i], k), dv = detail::derivative_of(variance_mm2[i], k);
      dA[std::size_t(k) * n + i] = dw / (2 * std::numbers::pi * v) - amp[i] * dv / v;
      dB[std::size_t(k) * n + i] = amp[i] * dv * (0.5 / (v * v));
    }
  }
  const std::size_t m = r_mm.size();
  std::vector<double> value(m), deriv(std::size_t(N) * m);
  detail::sum_gaussians(amp, b, N, dA.data(), dB.data(), r_mm, value.data(), deriv.data());
  for (std::size_t j = 0; j < m; ++j) {
    out[j] = T(value[j]);
    for (int k = 0; k < N; ++k) detail::set_derivative(out[j], k, deriv[std::size_t(k) * m + j]);
  }
}

template <typename T>
void QdGaussians<T>::disk_profile(const detail::DiskQuadrature& q, std::size_t n_radii, T* out) const {
  std::vector<T> at(q.t.size());
  profile(q.t, at.data());
  for (std::size_t j = 0; j < n_radii; ++j) out[j] = T(0.0);
  for (std::size_t k = 0; k < q.t.size(); ++k) out[q.owner[k]] += q.weight[k] * at[k];
}

template <typename T>
void QdGaussians<T>::disk_profile(std::span<const double> r_mm, double source_radius_mm, T* out) const {
  disk_profile(detail::disk_quadrature(r_mm, source_radius_mm), r_mm.size(), out);
}

template <typename T>
T QdGaussians<T>::operator()(double r_mm) const {
  // One radius: the direct sum in double, d(w g) = g dw + w g (r^2/(2 v^2) - 1/v) dv by hand.
  constexpr int N = detail::kJetSize<T>;
  require(std::isfinite(r_mm) && r_mm >= 0, "r_mm", r_mm, "must be finite and >= 0");
  const double r2 = r_mm * r_mm;
  double value = 0;
  std::array<double, N> deriv{};
  for (std::size_t i = 0; i < weight.size(); ++i) {
    const double v = detail::value_of(variance_mm2[i]), t = -r2 / (2 * v);
    if (t < -708) continue;  // e^{-708}: below the smallest normal double
    const double g = std::exp(t) / (2 * std::numbers::pi * v), w = detail::value_of(weight[i]);
    value += w * g;
    const double c = w * g * (r2 * 0.5 / (v * v) - 1 / v);
    for (int k = 0; k < N; ++k)
      deriv[k] += g * detail::derivative_of(weight[i], k) + c * detail::derivative_of(variance_mm2[i], k);
  }
  T out(value);
  for (int k = 0; k < N; ++k) detail::set_derivative(out, k, deriv[k]);
  return out;
}

template <typename T>
T QdGaussians<T>::total() const {
  T sum(0.0);
  for (const T& w : weight) sum += w;
  return sum;
}

}  // namespace appfab::optics
